// Camera-path metrics of disstab-metrics: stability score, residual jitter,
// cropping and distortion, all computed from 3x3 homographies. Pure maths on
// matrices: no images, no features (see features.hpp for those).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace disstab::metrics {

/// The path of a clip: path[0] = identity and path[t] = H_t * path[t-1],
/// where inter_frame[t-1] = H_t maps pixel coordinates of frame t-1 to those
/// of frame t. So path[t] maps frame-0 coordinates to frame-t coordinates
/// (where the content at a point of frame 0 appears in frame t). Every
/// product is normalised so that its [2][2] element is 1.
std::vector<cv::Matx33d> accumulate_path(const std::vector<cv::Matx33d>& inter_frame);

/// Share of the non-DC spectral energy of `signal` that lies in the lowest
/// `low_bins` non-DC bins: sum_{k=1..low_bins} |X_k|^2 / sum_{k=1..N/2} |X_k|^2
/// (X = DFT of the signal, N its length, N/2 rounded down). A signal whose
/// standard deviation is below `still_std` is taken as motionless and scores
/// 1. Empty for fewer than 2 * (low_bins + 1) samples (there would be no
/// high-frequency bins to compare with).
std::optional<double> low_frequency_energy_ratio(const std::vector<double>& signal,
                                                 int low_bins = 5, double still_std = 0.0);

/// Below these standard deviations a stability signal counts as "no
/// measurable motion" and scores 1 instead of a ratio of noise energies (on a
/// static shot the path is feature-matching noise, white, and the ratio
/// would be ~low_bins / (N/2) whatever the footage).
struct StillFloor {
    double translation_px = 0.1;  ///< of sqrt(P02^2 + P12^2), full-resolution pixels
    double rotation_rad = 5e-4;   ///< of atan2(P10, P00)
};

/// Motion below this many working-resolution pixels is imperceptible noise.
constexpr double kStillMotionPx = 0.1;

/// The floor for a frame of `size` analysed at `work_scale` (working /
/// full resolution): kStillMotionPx working pixels of translation, and the
/// rotation that moves the frame corners by as much.
StillFloor still_floor(cv::Size size, double work_scale);

struct StabilityScore {
    double translation = 0.0;  ///< score of sqrt(P02^2 + P12^2)
    double rotation = 0.0;     ///< score of atan2(P10, P00)
    double mean = 0.0;         ///< (translation + rotation) / 2, as DIFRINT reports it
};

/// The stability score of Liu et al. 2013 as the DIFRINT script computes it,
/// from an accumulated path (accumulate_path()). Pixel coordinates with the
/// origin at the top-left corner, as in the reference. Empty for paths
/// shorter than 2 * (low_bins + 1) frames.
std::optional<StabilityScore> stability_score(const std::vector<cv::Matx33d>& path,
                                              int low_bins = 5, const StillFloor& floor = {});

/// The four frame corners (0,0), (w-1,0), (w-1,h-1), (0,h-1).
std::array<cv::Point2d, 4> frame_corners(cv::Size size);

/// Apply a homography to a point.
cv::Point2d map_point(const cv::Matx33d& h, const cv::Point2d& p);

/// Result of filtering corner tracks: the RMS over corners and frames of the
/// filtered 2-D displacement, and the per-frame RMS over the four corners
/// (NaN for frames outside the filter window).
struct CornerRms {
    double rms_px = 0.0;
    int radius = 0;  ///< the half window used
    std::vector<double> per_frame_px;
    int frames_used = 0;
};

/// Residual jitter: track the four corners through the path
/// (path[t] applied to each corner), subtract a centred moving average of
/// +-radius frames from each track (a high-pass), and take the RMS of the
/// remaining 2-D displacements over corners and frames. Only frames with a
/// full window count; for clips shorter than 2*radius+1 frames the radius
/// shrinks to (N-1)/4, so that half of the frames count. Empty when fewer
/// than 5 frames.
std::optional<CornerRms> high_pass_corner_rms(const std::vector<cv::Matx33d>& path, cv::Size size,
                                              int radius = 15);

/// Slow deviation: the same corner tracks, low-passed by the same centred
/// moving average, the mean over the used frames removed per corner (a
/// constant framing offset is not an error) when `remove_mean`, then RMS.
std::optional<CornerRms> low_pass_corner_rms(const std::vector<cv::Matx33d>& path, cv::Size size,
                                             int radius = 15, bool remove_mean = true);

/// Cropping and distortion of one frame from the homography M that maps
/// input-frame coordinates to output-frame coordinates (both normalised to
/// the input frame size).
struct CropDistortion {
    double scale = 1.0;       ///< sqrt(|det A|), A the 2x2 affine part of M
    double cropping = 1.0;    ///< min(1, 1/scale): share of the field of view kept (linear)
    double distortion = 1.0;  ///< sigma_min / sigma_max of A (1: no anisotropy or shear)
};
CropDistortion crop_distortion(const cv::Matx33d& input_to_output);

}  // namespace disstab::metrics
