// border=crop and border=adaptive-zoom: the zoom about the frame centre that
// hides the pixels a correction leaves without a source.
#pragma once

#include <deque>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab {

/// The smallest zoom z >= 1 such that every output pixel of the frame
/// corrected by `correction` and then magnified by z about the centre has
/// a source pixel (its source lies within the centres of the frame's edge
/// pixels). `max_zoom` when no zoom is enough (a shift beyond half the
/// frame).
double covering_zoom(const RigidTransform& correction, cv::Size full_size, double max_zoom);

/// Chooses the border zoom frame by frame (the zoom applied on top of the
/// correction, multiplying any zoom the correction has of its own):
///
/// - crop, zoom_percent > 0: 1 + zoom_percent/100, fixed.
/// - crop, automatic, with a crop budget: 1 / (1 - crop_budget), fixed (every
///   smoother keeps its corrections inside the budget).
/// - crop, automatic, with max-shift-x, max-shift-y and max-angle all set:
///   the covering zoom of the largest correction the limits allow (the
///   corners of the limit box), fixed from the first frame.
/// - crop, automatic, otherwise: during the first warmup_frames frames the
///   target is the `percentile` of the covering zooms of the frames so far;
///   the zoom approaches it at most warmup_speed_percent per frame and never
///   decreases. At the end of the warm-up the target is frozen; the zoom
///   reaches it and then stays. Rarer, larger corrections show a thin
///   border (black, or what the edge mode gives).
/// - adaptive-zoom: the target is the largest covering zoom of the last
///   hold_frames frames, capped at 1 + zoom_percent/100 (max_zoom_percent
///   when 0). The zoom moves towards a higher target by zoom_speed_percent
///   per frame; towards a lower one only once the target is kReleaseBand
///   below it, and then at half that speed, down to the target. On shake
///   this halves the reversals of the zoom and the frames showing a border
///   against a plain rate-limited follower, for +0.5% of mean zoom
///   (tests/core/test_zoom_policy.cpp). A sudden large correction shows a
///   border until the zoom has caught up.
/// - every other border kind: 1.
class ZoomPolicy {
public:
    /// adaptive-zoom: how far the target must fall below the zoom before it
    /// zooms out, and the speed it then does, as a fraction of zoom-speed.
    static constexpr double kReleaseBand = 0.02;
    static constexpr double kReleaseSpeed = 0.5;

    ZoomPolicy() = default;
    ZoomPolicy(const BorderOptions& options, const CorrectionLimits& limits);

    /// Adopt new options and limits; the zoom restarts (from 1) when they
    /// change what the policy does.
    void configure(const BorderOptions& options, const CorrectionLimits& limits);

    /// The border zoom for the next frame, given the correction it gets
    /// (zoom: the correction's own, from motion-model=similarity).
    double next(const ZoomedTransform& correction, cv::Size full_size);

    /// Start again from zoom 1 (the frame size changed).
    void reset();

    double zoom() const { return zoom_; }

private:
    double max_zoom() const;
    double limits_zoom(cv::Size full_size) const;

    BorderOptions options_;
    CorrectionLimits limits_;
    double zoom_ = 1.0;
    double target_ = 1.0;
    int frames_ = 0;
    bool releasing_ = false;  ///< adaptive-zoom: zooming out towards the target
    cv::Size size_;
    std::vector<double> history_;  ///< crop warm-up: covering zooms so far
    std::deque<double> recent_;    ///< adaptive-zoom: the last hold_frames covering zooms
};

}  // namespace disstab
