// The streaming analyser of disstab-metrics: frames go in one at a time
// (output, and optionally the matching input and clean frames), the report
// with every metric that can be computed comes out at the end.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "metrics/features.hpp"
#include "metrics/image.hpp"
#include "metrics/path.hpp"
#include "metrics/truth.hpp"

namespace disstab::metrics {

struct AnalyserOptions {
    FeatureOptions features;
    double itf_centre_fraction = 0.8;  ///< share of width and height used by the PSNR
    double psnr_cap_db = kPsnrCapDb;
    int jitter_radius = 15;  ///< moving-average half window, frames
    int low_bins = 5;        ///< stability: low-frequency bins
};

/// Everything measured on one frame. Fits map the earlier / reference frame
/// to this output frame; NaN where not measured.
struct FrameRecord {
    int frame = 0;
    Fit inter;  ///< output t-1 -> output t, FeatureMatcher::motion() (not ok for frame 0)
    double psnr_output_db = std::numeric_limits<double>::quiet_NaN();  ///< PSNR(out t-1, out t)
    double psnr_input_db = std::numeric_limits<double>::quiet_NaN();   ///< PSNR(in t-1, in t)
    double black_border = 0.0;  ///< black_border_fraction() of the output frame
    bool has_input = false;
    Fit input_to_output;  ///< input t -> output t, in input-frame pixels
    CropDistortion crop;  ///< from input_to_output when ok
    bool has_clean = false;
    Fit clean_to_output;  ///< clean t -> output t (similarity)
};

/// Where the ground-truth path of the output came from.
enum class TruthSource { None, Clean, TruthAndMotion, TruthAndInput };
const char* truth_source_name(TruthSource s);

/// A frame with more black border than this share counts as showing one.
constexpr double kBlackFrameThreshold = 0.001;

struct Report {
    int frames = 0;        ///< output frames analysed
    int input_frames = 0;  ///< of which with an input frame
    int clean_frames = 0;  ///< of which with a clean frame
    cv::Size output_size, input_size, clean_size;
    AnalyserOptions options;

    int inter_frame_failures = 0;  ///< output pairs without a camera-motion fit (identity used)
    std::optional<StabilityScore> stability;

    int input_output_failures = 0;  ///< frames with an input but no input->output fit
    std::optional<double> cropping_mean, cropping_min;
    std::optional<double> distortion_mean, distortion_min;

    std::optional<double> itf_db, itf_input_db, itf_gain_db;

    /// Black border in the output (black_border_fraction()): mean and worst
    /// frame share of the frame, and the share of frames showing any (more
    /// than kBlackFrameThreshold of the frame).
    std::optional<double> black_border_mean, black_border_max, black_border_frames;

    std::optional<double> residual_jitter_px;
    std::vector<double> residual_jitter_per_frame;  ///< NaN outside the window

    TruthSource truth_source = TruthSource::None;
    int clean_failures = 0;  ///< frames with a clean frame but no fit (held)
    std::optional<double> true_residual_jitter_px;
    std::optional<double> follow_error_px;
    std::vector<double> true_jitter_per_frame, follow_error_per_frame;

    std::optional<EstimationError> estimation;

    std::vector<FrameRecord> per_frame;
    std::vector<cv::Matx33d> path;   ///< accumulated output path
    std::vector<std::string> notes;  ///< why a metric is missing, and similar
};

class Analyser {
public:
    explicit Analyser(const AnalyserOptions& options = {});

    /// The next frame. `input` (the unstabilized frame) and `clean` (the
    /// unshaken render, rendered at the intended pose) may be empty.
    void push(const cv::Mat& output, const cv::Mat& input = cv::Mat(),
              const cv::Mat& clean = cv::Mat());

    int frames() const { return int(records_.size()); }

    /// Summarise. `truth` and `motion` (either may be null) enable the
    /// ground-truth metrics.
    Report finish(const std::vector<TruthRow>* truth = nullptr,
                  const std::vector<MotionRow>* motion = nullptr) const;

private:
    AnalyserOptions options_;
    FeatureMatcher matcher_;
    std::vector<FrameRecord> records_;
    cv::Size output_size_, input_size_, clean_size_;
    cv::Mat prev_output_grey_, prev_input_grey_;
    FrameFeatures prev_output_features_;
    std::vector<char> prev_camera_cells_;  ///< grid cells the previous camera motion won
};

/// All metrics of in-memory clips (frame i of each vector belongs together;
/// `input` and `clean` may be empty or shorter than `output`).
Report analyse(const std::vector<cv::Mat>& output, const std::vector<cv::Mat>& input = {},
               const std::vector<cv::Mat>& clean = {}, const std::vector<TruthRow>* truth = nullptr,
               const std::vector<MotionRow>* motion = nullptr, const AnalyserOptions& options = {});

}  // namespace disstab::metrics
