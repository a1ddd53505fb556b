// motion-model=similarity: the path's zoom, smoothed by a smoother of the
// same kind as the rigid path's. A TrajectorySmoother is tuned in pixels, so
// the zoom goes in as a displacement: log(zoom) times the distance from the
// centre to the frame corner (what a zoom moves the corner by, to first
// order), in x, with y and the angle 0.
#pragma once

#include <cmath>
#include <memory>
#include <optional>

#include <opencv2/core.hpp>

#include "disstab/trajectory_smoother.hpp"

namespace disstab {

class ZoomSmoother {
public:
    explicit ZoomSmoother(std::unique_ptr<TrajectorySmoother> smoother)
        : smoother_(std::move(smoother)) {}

    void push(double zoom, cv::Size size) {
        smoother_->push({std::log(zoom) * lever_px(size), 0, 0});
    }
    /// The smoothed zoom of the oldest pushed frame, of size `size`.
    std::optional<double> pop(cv::Size size) {
        const std::optional<RigidTransform> z = smoother_->pop_smoothed();
        if (!z) return std::nullopt;
        return std::exp(z->dx_px / lever_px(size));
    }
    void drain() { smoother_->drain(); }
    void reset() { smoother_->reset(); }
    void retune(const StabilizerConfig& config) { smoother_->retune(config); }

    /// From the centre to the corner of the frame, pixels.
    static double lever_px(cv::Size size) { return 0.5 * std::hypot(size.width, size.height); }

private:
    std::unique_ptr<TrajectorySmoother> smoother_;
};

}  // namespace disstab
