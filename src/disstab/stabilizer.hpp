// The facade the GStreamer element talks to: frames in, per-frame motion and
// correction out, in push order, possibly some frames later. It runs the
// stages in the order the data flows (docs/architecture.md): motion source
// (the estimator on analysis frames, or transform-file replay), camera path,
// planner, correction policy, renderer; the factory builds them from the
// configuration.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/camera_path.hpp"
#include "disstab/compensator.hpp"
#include "disstab/config.hpp"
#include "disstab/correction_policy.hpp"
#include "disstab/factory.hpp"
#include "disstab/frame_result.hpp"
#include "disstab/luma_source.hpp"
#include "disstab/motion_estimate.hpp"
#include "disstab/motion_estimator.hpp"
#include "disstab/path_planner.hpp"
#include "disstab/plane_format.hpp"
#include "warp/frame_renderer.hpp"

namespace disstab {

class TransformWriter;
class TransformLog;
class WorkerPool;

enum class LogLevel { Debug, Info, Warning };
using Logger = std::function<void(LogLevel, const std::string&)>;

class Stabilizer {
public:
    /// stages: builds the stages for a configuration (at construction and
    /// at every rebuild); make_stages() unless a test scripts one.
    explicit Stabilizer(const StabilizerConfig& config, Logger log = {},
                        StageFactory stages = make_stages);
    ~Stabilizer();

    /// Apply a new configuration at a frame boundary: retunes in place, or
    /// rebuilds when needs_rebuild() says so. A rebuild starts a new path;
    /// frames pushed before it are finished with the old path and settings
    /// and stay poppable, in order (nothing is dropped).
    void configure(const StabilizerConfig& config);
    const StabilizerConfig& config() const { return config_; }

    /// Analyse a new frame (a view; not kept). Throws std::invalid_argument
    /// for a type that does not match `source`. pts_ns only goes to the
    /// transform file and matches transform_input records by timestamp.
    void push(const cv::Mat& frame, LumaSource source, std::int64_t pts_ns = -1);

    /// The result for the oldest pushed frame once it is decided. Each
    /// result handed out is recorded in the transform file, when there is
    /// one: the file has one line per output frame.
    std::optional<FrameResult> pop();

    /// Render the output frame of a popped result: every plane of `in`
    /// warped into `out` by result.applied(), with the border policy
    /// (FrameRenderer; fill-previous keeps the previous output). Call once
    /// per output frame, in pop order.
    void render(const FrameResult& result, const std::vector<cv::Mat>& in,
                std::vector<cv::Mat>& out, const std::vector<PlaneFormat>& planes);

    /// End of stream: every pushed frame becomes poppable.
    void drain();

    /// Forget the trajectory and the previous frame; pending results are
    /// dropped (the element drops the frames it holds): flush, caps change.
    void reset();

    /// The stream jumps (DISCONT, lost frames): frames already pushed are
    /// finished with the path they had (they stay poppable), and the next
    /// frame starts a new path. Nothing is dropped.
    void discontinuity();

    /// Frames a result lags its push: what the element reports as latency.
    int latency_frames() const;

    const Compensator& compensator() const { return *stages_.compensator; }

private:
    /// A pushed frame; decided once its correction is known.
    struct Queued {
        FrameResult result;
        bool decided = false;
    };

    void build();
    void restart();
    void make_pool();
    void open_files();
    void log(LogLevel level, const std::string& text) const;
    void push_analysed(FrameResult& result, const cv::Mat& frame, LumaSource source);
    void push_from_file(FrameResult& result);
    const std::vector<RigidTransform>& recorded_plan(cv::Size size);
    void plan(FrameResult& result);
    void decide_planned();
    void analysis_frame(const cv::Mat& frame, LumaSource source, cv::Size size);
    MotionEstimate estimate_full_res(const cv::Mat& from, const cv::Mat& to, cv::Size full) const;

    StabilizerConfig config_;
    Logger log_;
    StageFactory make_stages_;
    Stages stages_;
    CorrectionPolicy correction_;
    FrameRenderer renderer_;
    std::unique_ptr<WorkerPool> pool_;
    int pool_threads_ = -1;
    std::unique_ptr<TransformWriter> writer_;
    std::string writer_path_;
    std::unique_ptr<TransformLog> input_;  ///< transform-input: the motion source
    bool warned_input_ = false;
    std::vector<RigidTransform> recorded_plan_;  ///< resmooth + planner: per record of input_
    cv::Size recorded_plan_size_;
    cv::Mat prev_analysis_, curr_analysis_, scratch_;
    bool have_prev_ = false;
    bool warned_small_ = false;
    std::uint64_t pushed_ = 0;
    /// Every pushed frame not yet popped, oldest first: the decided ones,
    /// then those waiting for the planner.
    std::deque<Queued> queue_;
};

}  // namespace disstab
