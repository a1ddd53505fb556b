// Everything known about one frame once its correction is decided: what the
// stabilizer hands out (pop()), the renderer warps by, and the transform
// file records.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "disstab/motion_estimate.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab {

/// All translations in full-resolution pixels, about frame_centre(size).
struct FrameResult {
    std::uint64_t index = 0;       ///< push count since construction
    std::int64_t pts_ns = -1;      ///< as pushed (-1: none); for the transform file
    cv::Size size;                 ///< the full-resolution frame size
    bool analysed = false;         ///< false: too small, or first frame after a reset
    MotionEstimate estimate;       ///< motion from the previous frame to this one
    RigidTransform raw_path;       ///< accumulated estimate since the last reset
    RigidTransform smoothed_path;  ///< what the planner wants the path to be
    RigidTransform correction;     ///< input -> output transform to apply (before the zoom)
    /// Zoom about the centre applied after `correction`: the border zoom
    /// (crop, adaptive-zoom) times the path's (motion-model=similarity).
    double zoom = 1.0;
    double raw_zoom = 1.0;       ///< motion-model=similarity: accumulated zoom of the path
    double smoothed_zoom = 1.0;  ///< ... and its smoothed value
    bool reanchored = false;     ///< compensation=reference: this frame became the reference
    bool limited = false;        ///< the correction was clamped by the limits
    /// Share of the correction applied (do no harm, src/trust/): 1 while
    /// the estimates are trusted, eased towards 0 while they are not.
    double correction_gain = 1.0;

    /// What the compensator applies: a point p of the input lands at
    /// apply(applied(), p, frame_centre(size)) in the output.
    ZoomedTransform applied() const { return {correction, zoom}; }
    /// The raw path as a transform from the path's first frame to this one.
    ZoomedTransform raw_view() const { return {raw_path, raw_zoom}; }
    /// The smoothed path, zoom included.
    ZoomedTransform smoothed_view() const { return {smoothed_path, smoothed_zoom}; }
};

}  // namespace disstab
