// The facade the GStreamer element talks to: frames in, per-frame motion and
// correction out, in push order, possibly some frames later.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/compensator.hpp"
#include "disstab/config.hpp"
#include "disstab/frame_result.hpp"
#include "disstab/motion_estimate.hpp"
#include "disstab/motion_estimator.hpp"
#include "disstab/plane_format.hpp"
#include "disstab/trajectory_smoother.hpp"
#include "warp/frame_renderer.hpp"
#include "warp/zoom_policy.hpp"

namespace disstab {

class TransformWriter;
class TransformLog;
class WorkerPool;

enum class LogLevel { Debug, Info, Warning };
using Logger = std::function<void(LogLevel, const std::string&)>;

/// How to read luma from the frame passed to Stabilizer::push().
enum class LumaSource {
    Grey,  ///< CV_8UC1: luma plane of a YUV frame, or GRAY8
    RGBA,  ///< CV_8UC4 with R, G, B at bytes 0, 1, 2 (RGBA, RGBx)
    BGRA,  ///< CV_8UC4 with B, G, R at bytes 0, 1, 2 (BGRA, BGRx)
};

class Stabilizer {
public:
    explicit Stabilizer(const StabilizerConfig& config, Logger log = {});
    ~Stabilizer();

    /// Apply a new configuration at a frame boundary: retunes in place, or
    /// rebuilds (and resets) when needs_rebuild() says so.
    void configure(const StabilizerConfig& config);
    const StabilizerConfig& config() const { return config_; }

    /// Analyse a new frame (a view; not kept). Throws std::invalid_argument
    /// for a type that does not match `source`. pts_ns only goes to the
    /// transform file and matches transform_input records by timestamp.
    void push(const cv::Mat& frame, LumaSource source, std::int64_t pts_ns = -1);

    /// The result for the oldest pushed frame once it is decided (and
    /// written to the transform file, when there is one).
    std::optional<FrameResult> pop();

    /// Render the output frame of a popped result: every plane of `in`
    /// warped into `out` by result.applied(), with the border policy
    /// (FrameRenderer; fill-previous keeps the previous output). Call once
    /// per output frame, in pop order.
    void render(const FrameResult& result, const std::vector<cv::Mat>& in, std::vector<cv::Mat>& out,
                const std::vector<PlaneFormat>& planes);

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

    const Compensator& compensator() const { return *compensator_; }

private:
    void open_files();
    void make_pool();
    void push_from_file(FrameResult& result);
    void finish_result(FrameResult& r, bool from_path);
    void build();
    void log(LogLevel level, const std::string& text) const;
    void finish_pending();
    void analysis_frame(const cv::Mat& frame, LumaSource source, cv::Size size);
    MotionEstimate estimate_full_res(const cv::Mat& from, const cv::Mat& to, cv::Size full) const;
    void advance_path(FrameResult& result, cv::Size full);
    void trust_or_hold(MotionEstimate& e) const;
    std::optional<FrameResult> pop_from_smoother();

    StabilizerConfig config_;
    Logger log_;
    std::unique_ptr<MotionEstimator> estimator_;
    std::unique_ptr<TrajectorySmoother> smoother_;
    std::unique_ptr<Compensator> compensator_;
    /// motion-model=similarity: the log of the path's zoom, smoothed by a
    /// second smoother of the same kind (in pixels at the frame corner).
    std::unique_ptr<TrajectorySmoother> zoom_smoother_;
    ZoomPolicy zoom_policy_;
    FrameRenderer renderer_;
    std::unique_ptr<WorkerPool> pool_;
    int pool_threads_ = -1;
    std::unique_ptr<TransformWriter> writer_;
    std::string writer_path_;
    std::unique_ptr<TransformLog> input_;
    bool warned_input_ = false;
    cv::Mat prev_analysis_, curr_analysis_, scratch_;
    cv::Mat reference_analysis_;       ///< compensation=reference: the anchor frame
    RigidTransform reference_path_;    ///< raw path of the anchor frame
    double reference_zoom_ = 1.0;
    bool have_reference_ = false;
    bool have_prev_ = false;
    bool warned_small_ = false;
    std::uint64_t pushed_ = 0;
    RigidTransform raw_path_;
    double raw_zoom_ = 1.0;
    std::deque<FrameResult> pending_;  ///< pushed, smoothed path not yet known
    std::deque<FrameResult> ready_;    ///< finished by a discontinuity, not yet popped
};

}  // namespace disstab
