// When not to trust a motion estimate (issue 12): every method's own
// confidence (inlier support, residual, texture: each estimator's) is
// combined with temporal consistency, and an estimate that is both weak and
// out of line with the recent motion is not warped by. Method-independent:
// it sees only MotionEstimate values, in full-resolution pixels.
#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/motion_estimate.hpp"

namespace disstab {

/// What MotionTrust decided about one estimate.
struct TrustVerdict {
    double confidence = 0.0;   ///< combined: estimator confidence x temporal consistency, 0..1
    double consistency = 1.0;  ///< the temporal part alone, 0..1
};

class MotionTrust {
public:
    explicit MotionTrust(const MotionTrustOptions& options = {}) : options_(options) {}

    /// Judge the estimate of the next frame pair (motion in the pixels of
    /// frames of `size`). The estimate itself is not changed.
    TrustVerdict assess(const MotionEstimate& e, cv::Size size);

    /// Forget the history (a discontinuity).
    void reset();

    /// New options; the history stays.
    void retune(const MotionTrustOptions& options) { options_ = options; }

private:
    MotionTrustOptions options_;
    std::optional<RigidTransform> last_measured_;  ///< the previous estimate, trusted or not
    std::optional<RigidTransform> last_trusted_;   ///< the last estimate that was trusted
    double spread_px_ = 0.0;                       ///< running mean step between motions (clipped)
    bool previous_ok_ = true;  ///< the previous frame had an estimate (or none was seen yet)
};

/// RMS over the four corners of a frame of `size` of the distance between
/// where `a` and where `b` take them: one number for "how different are
/// these two motions", rotation included.
double corner_distance_px(const RigidTransform& a, const RigidTransform& b, cv::Size size);

}  // namespace disstab
