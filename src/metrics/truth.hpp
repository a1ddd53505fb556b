// Ground truth for disstab-metrics: the generator's truth CSV
// (tools/disstab-make-sample), the element's motion CSV (tools/disstab-demo),
// rigid poses in disstab's convention, and the metrics that need them.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace disstab::metrics {

/// A rigid transform in disstab's convention (disstab/rigid_transform.hpp):
/// p' = R(theta) (p - c) + c + (x, y), R(a) = [cos a, -sin a; sin a, cos a],
/// c the frame centre ((w-1)/2, (h-1)/2).
struct Pose {
    double x_px = 0.0;
    double y_px = 0.0;
    double theta_rad = 0.0;
};

/// ((w-1)/2, (h-1)/2): the centre disstab rotates about.
cv::Point2d pixel_centre(cv::Size size);

/// The 3x3 matrix of a pose about centre c.
cv::Matx33d pose_matrix(const Pose& pose, const cv::Point2d& c);

/// One row of the truth CSV: the camera pose of frame n (how the scene plane
/// appears in the shaky frame), the intended (jitter-free) pose and the true
/// inter-frame motion from frame n-1 (zero for frame 0). Angles in radians.
struct TruthRow {
    int frame = 0;
    Pose pose;
    Pose intended;
    Pose motion;
};

/// One row of disstab-demo's motion CSV: the element's estimate of the motion
/// from the previous frame (dx, dy, dtheta) and the correction it applied to
/// this frame (correction-x/-y/-theta; absent in older files).
struct MotionRow {
    int frame = 0;
    Pose motion;
    bool has_correction = false;
    Pose correction;
};

/// Parse the CSVs (header line with column names, then one row per frame;
/// columns are found by name, others ignored; angles in the files are in
/// degrees). Throw std::runtime_error naming `source` and the line on a
/// missing column or an unparsable number.
std::vector<TruthRow> read_truth_csv(std::istream& in, const std::string& source = "truth CSV");
std::vector<MotionRow> read_motion_csv(std::istream& in, const std::string& source = "motion CSV");
/// The same from files; throw std::runtime_error when the file cannot be read.
std::vector<TruthRow> read_truth_csv_file(const std::string& path);
std::vector<MotionRow> read_motion_csv_file(const std::string& path);

/// Error of the element's inter-frame motion estimates against the truth
/// motion, over the frames present in both files except frame 0 (where both
/// are zero by definition).
struct EstimationError {
    double translation_rms_px = 0.0;  ///< sqrt(mean((dx-tx)^2 + (dy-ty)^2))
    double rotation_rms_deg = 0.0;    ///< sqrt(mean((dtheta-ttheta)^2))
    int frames = 0;
    std::vector<double> per_frame_px;  ///< indexed by frame number, NaN where not compared
    std::vector<double> per_frame_deg;
};
std::optional<EstimationError> estimation_error(const std::vector<TruthRow>& truth,
                                                const std::vector<MotionRow>& motion);

/// D_t = M_t * Pose_t * Intended_t^-1 for t = 0..count-1: where output frame t
/// shows what the intended (jitter-free) camera shows at a point, with M_t
/// the input -> output transform of frame t (the correction, or a measured
/// homography). Frames whose M_t is missing reuse the nearest earlier one
/// (the first available one at the start). Empty when `truth` has fewer than
/// `count` rows or no M_t is available. Frame t is truth[t] (rows in order).
std::vector<cv::Matx33d> output_vs_intended(
    const std::vector<TruthRow>& truth,
    const std::vector<std::optional<cv::Matx33d>>& input_to_output, cv::Size frame_size);

/// The corrections of motion.csv as input -> output matrices for frames
/// 0..count-1 (missing rows or columns: empty entries).
std::vector<std::optional<cv::Matx33d>> corrections_as_matrices(
    const std::vector<MotionRow>& motion, int count, cv::Size frame_size);

}  // namespace disstab::metrics
