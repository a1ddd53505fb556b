// Scores of a planned path on the TRUE camera path of a generated clip (no
// estimation error): the measures bench/smoother-tradeoff reports for every
// planner and look-ahead, computed with the same definitions as
// disstab-metrics' truth-based measures (docs/metrics.md), so that the
// numbers agree with bench/compare's.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "metrics/truth.hpp"

namespace disstab::metrics {

/// The largest s in [0, 1] such that the centred rectangle of s*(w-1) by
/// s*(h-1) (the output frame magnified by 1/s about the centre) has a
/// source pixel everywhere in the frame corrected by `correction`
/// (input -> output, disstab's rigid convention about the frame centre):
/// the linear share of the frame a crop border keeps for this frame, i.e.
/// 1 / the covering zoom of src/warp/zoom_policy.hpp. Exact for a rigid
/// correction (the rectangle is inside the convex warped frame when its four
/// corners are).
double kept_fraction(const Pose& correction, cv::Size size);

struct PlanScore {
    /// disstab-metrics' true_residual_jitter_px: corner high-pass RMS of
    /// D_t = C_t Pose_t Intended_t^-1, +-radius frames.
    double true_jitter_px = 0.0;
    /// disstab-metrics' follow_error_px: the low-passed corner deviation of
    /// D_t, its mean removed (lag behind a pan, slow drift), RMS ...
    double follow_error_px = 0.0;
    /// ... and its worst frame.
    double follow_peak_px = 0.0;
    /// min over frames of kept_fraction(): the fixed crop that shows no
    /// border on any frame (1: no crop needed).
    double crop = 1.0;
    /// mean over frames of kept_fraction() (what a per-frame zoom would keep).
    double crop_mean = 1.0;
    /// Frame-to-frame acceleration of what the output shows (the frame
    /// corners through O_t = C_t Pose_t: second differences over frames,
    /// RMS over corners), RMS over the frames and worst frame, and the same
    /// for the input (Pose_t alone).
    double accel_rms_px = 0.0;
    double accel_peak_px = 0.0;
    double input_accel_rms_px = 0.0;
    double input_accel_peak_px = 0.0;
    int frames = 0;
};

/// Score the corrections C_t (input -> output, one per truth row) of a path
/// planned over the true camera path `truth`. Empty when there are fewer
/// than 5 frames or the sizes differ.
std::optional<PlanScore> score_plan(const std::vector<TruthRow>& truth,
                                    const std::vector<Pose>& corrections, cv::Size size,
                                    int radius = 15);

}  // namespace disstab::metrics
