#include "trust/border_and_consistency_check.hpp"

#include <algorithm>

namespace disstab {

BorderAndConsistencyCheck::BorderAndConsistencyCheck(const StabilizerConfig& config)
    : border_options_(config.border_probe),
      fit_rotation_(config.motion_model != MotionModel::Translation),
      border_(config.border_probe),
      trust_(config.trust),
      easing_(config.easing) {}

void BorderAndConsistencyCheck::retune(const StabilizerConfig& config) {
    border_options_ = config.border_probe;
    fit_rotation_ = config.motion_model != MotionModel::Translation;
    border_ = BorderProbe(config.border_probe);
    trust_.retune(config.trust);
    easing_.retune(config.easing);
}

void BorderAndConsistencyCheck::restart() {
    last_step_px_ = 0;
    trust_.reset();
    easing_.reset();
}

MotionEstimate BorderAndConsistencyCheck::check(const cv::Mat& from, const cv::Mat& to,
                                                MotionEstimate e, cv::Size full, bool consecutive) {
    ask_the_border(from, to, e, full, consecutive);
    // Temporal consistency compares motions between consecutive frames; a
    // motion against a reference frame is a different quantity.
    if (consecutive) e.confidence = trust_.assess(e, full).confidence;
    return e;
}

double BorderAndConsistencyCheck::correction_gain(const MotionEstimate& final_estimate) {
    return easing_.next(final_estimate.ok ? final_estimate.confidence : 0.0);
}

// The border's say (src/trust/border_probe.hpp), in analysis pixels: where
// the ring along the frame's edges agrees on a motion other than the
// estimate, the estimate followed something in front of the background and
// the border's motion replaces it.
void BorderAndConsistencyCheck::ask_the_border(const cv::Mat& from, const cv::Mat& to,
                                               MotionEstimate& e, cv::Size full, bool consecutive) {
    // Only a check: where the estimator found nothing (weak texture), a
    // motion made from the ring alone was measured to do harm (0.99x on
    // weak-texture): never an estimate from nothing.
    if (!border_options_.enabled || !e.ok) return;
    // motion-model=translation leaves a roll out of the estimate on purpose
    // (src/factory.cpp): the ring would see the roll as a residual and
    // replace the estimate by one that has it. No check there.
    if (!fit_rotation_) return;
    const double sx = double(from.cols) / full.width;
    const double sy = double(from.rows) / full.height;
    const RigidTransform m{e.motion.dx_px * sx, e.motion.dy_px * sy, e.motion.angle_rad};
    // Each frame is blurred by the steps on both sides of it: the larger of
    // this step and the previous one (at the corners) sets the ring's
    // low-pass. A motion against a reference frame is no step: no blur
    // follows from it.
    double blur_px = 0.0;
    if (consecutive) {
        const double step_px = corner_distance_px(m, {}, from.size());
        blur_px = std::max(step_px, last_step_px_);
        last_step_px_ = step_px;
    }
    BorderVerdict v = border_.check(from, to, m, blur_px);
    // The blur follows from the estimate: a wrong estimate of a large motion
    // narrows the low-pass for a blur the frames do not have, and the ring,
    // whose broad peaks then disagree, could not correct it. Where it has no
    // say so, it is asked again as for a small motion. On a phone video
    // following a drone over a marble floor (../shared/clips/
    // drone_chase_indoor.mp4) method=anisotropy's estimates are off by
    // 10-25 px on a few frames that the ring corrected before its low-pass;
    // with the low-pass alone it no longer did, and the output was shakier
    // than the input (0.54 against 0.34 px/frame^2; 0.14 with this).
    if (!v.has_say && blur_px > 0) {
        blur_px = 0.0;
        v = border_.check(from, to, m, blur_px);
    }
    if (!v.has_say || v.residual_px < border_options_.override_px) return;
    RigidTransform b = compose(v.residual, m);
    // Once more from there: near zero shift the patches overlap the most and
    // their peaks are the sharpest.
    const BorderVerdict again = border_.check(from, to, b, blur_px);
    if (again.has_say) b = compose(again.residual, b);
    e.motion = {b.dx_px / sx, b.dy_px / sy, b.angle_rad};
    e.scale = 1.0;
    // As sure as the share of the ring that agrees.
    e.confidence = std::max(e.confidence, double(v.agreeing) / 8.0);
    e.support = v.agreeing;
}

}  // namespace disstab
