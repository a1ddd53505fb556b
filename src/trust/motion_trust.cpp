#include "trust/motion_trust.hpp"

#include <algorithm>
#include <cmath>

namespace disstab {

double corner_distance_px(const RigidTransform& a, const RigidTransform& b, cv::Size size) {
    const cv::Point2d c = frame_centre(size);
    const cv::Point2d corners[4] = {{0.0, 0.0},
                                    {size.width - 1.0, 0.0},
                                    {0.0, size.height - 1.0},
                                    {size.width - 1.0, size.height - 1.0}};
    double s = 0.0;
    for (const auto& p : corners) {
        const cv::Point2d d = apply(a, p, c) - apply(b, p, c);
        s += d.dot(d);
    }
    return std::sqrt(s / 4.0);
}

void MotionTrust::reset() {
    last_measured_.reset();
    last_trusted_.reset();
    spread_px_ = 0.0;
    previous_ok_ = true;
}

// Temporal consistency: a camera does not change its motion arbitrarily
// from one frame to the next, but shake does change it, so "arbitrarily" is
// measured against the running spread of the steps between trusted motions
// (large on extreme shake, small on a steady shot). The step is taken to the
// nearer of the last trusted motion and the last measured one: after one
// wild estimate the next normal one is consistent with the last trusted, and
// the second frame of a real new motion (the start of a pan) is consistent
// with the first, so a change of motion is believed once it is seen twice.
TrustVerdict MotionTrust::assess(const MotionEstimate& e, cv::Size size) {
    TrustVerdict v;
    v.confidence = e.ok ? e.confidence : 0.0;
    if (!options_.enabled) return v;
    const double diagonal = std::hypot(size.width, size.height);
    const double floor_px = options_.min_spread_fraction * diagonal;
    // Before any step is seen, shake of any size is plausible: the prior
    // spread is wide, so the first frames of a path are not doubted.
    const double spread = std::max(
        spread_px_ > 0.0 ? spread_px_ : options_.initial_spread_fraction * diagonal, floor_px);
    double step = 0.0;
    bool have_step = false;
    if (e.ok && last_trusted_) {
        step = corner_distance_px(e.motion, *last_trusted_, size);
        have_step = true;
    }
    if (e.ok && last_measured_) {
        const double s = corner_distance_px(e.motion, *last_measured_, size);
        step = have_step ? std::min(step, s) : s;
        have_step = true;
    }
    if (have_step) {
        const double k = step / (options_.consistency_spreads * spread);
        v.consistency = std::exp(-0.5 * k * k);
    }
    const double own = std::clamp(e.confidence / options_.full_confidence, 0.0, 1.0);
    // A weak estimate right after a frame with none has nothing to be
    // consistent with: on weak texture those are the few vectors noise
    // happened to line up (block at 0.11-0.15 among frames of 0, each a
    // jump of several px into the path, eased back over 10 frames). Alone
    // it counts only as far as it is a clear majority by itself.
    if (e.ok && !previous_ok_) v.consistency = std::min(v.consistency, own);
    previous_ok_ = e.ok;
    // The reported confidence stays on the estimator's scale (0.5 is a
    // clear majority), only discounted by the consistency.
    v.confidence *= v.consistency;
    if (e.ok) last_measured_ = e.motion;
    // The spread learns from every step, each clipped to a few spreads: one
    // wild estimate widens it by a fraction, a shake that really is larger
    // (extreme shake) widens it within a few frames.
    if (have_step) {
        const double clipped = std::min(step, options_.spread_clip * spread);
        spread_px_ = spread + options_.spread_rate * (clipped - spread);
    }
    if (e.ok && own * v.consistency >= 0.5) last_trusted_ = e.motion;
    return v;
}

}  // namespace disstab
