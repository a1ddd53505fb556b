// What a motion estimator says about one pair of frames.
#pragma once

#include "disstab/rigid_transform.hpp"

namespace disstab {

/// Inter-frame motion of the image content: a point p of the previous frame
/// appears at apply(motion, p, frame_centre) in the current frame.
struct MotionEstimate {
    RigidTransform motion;    ///< in pixels of the frames that were compared
    double confidence = 0.0;  ///< 0 (no information: motion is identity) .. 1
    bool ok = false;          ///< false: no usable estimate, motion is identity
    int clusters = 0;         ///< clusters found (kmeans only), for diagnostics
    int support = 0;          ///< correspondences that support the motion
    /// Zoom between the frames (motion-model=similarity, methods that fit
    /// one): the content moves by ZoomedTransform{motion, scale}, i.e. p
    /// appears at c + scale (R (p - c) + t). 1 otherwise.
    double scale = 1.0;
};

}  // namespace disstab
