// The peak of a circular correlation surface, to a sub-pixel shift: shared
// by method=phase (src/estimators/phase_correlation_estimator.cpp) and the
// border ring's check (src/trust/border_probe.cpp).
#pragma once

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

namespace disstab {

/// Offset of the peak from the centre sample, -0.5..0.5. A low-passed
/// peak is close to a Gaussian, whose log is a parabola: exact for a
/// Gaussian, and measured within 0.015 px on the synthetic scene (a
/// parabola on the values themselves is off by up to 0.04 px).
/// Non-positive samples have no log: then the parabola on the values.
inline double peak_offset(double left, double centre, double right) {
    if (left > 0 && centre > 0 && right > 0) {
        const double l = std::log(left), c = std::log(centre), r = std::log(right);
        const double curvature = l - 2 * c + r;
        if (curvature < 0) return std::clamp(0.5 * (l - r) / curvature, -0.5, 0.5);
    }
    const double curvature = left - 2 * centre + right;
    return curvature < 0 ? std::clamp(0.5 * (left - right) / curvature, -0.5, 0.5) : 0.0;
}

struct CorrelationPeak {
    cv::Point2d shift_px;  ///< the shift the peak stands for, sub-pixel
    double value = 0.0;    ///< the surface at its maximum
};

/// The maximum of a CV_32F correlation surface whose indices are circular
/// (past the middle they are negative shifts), refined by peak_offset() on
/// its neighbours in x and in y.
inline CorrelationPeak circular_peak(const cv::Mat& surface) {
    cv::Point at;
    CorrelationPeak p;
    cv::minMaxLoc(surface, nullptr, &p.value, nullptr, &at);
    const int w = surface.cols, h = surface.rows;
    auto value = [&](int x, int y) { return double(surface.at<float>((y + h) % h, (x + w) % w)); };
    const double dx = peak_offset(value(at.x - 1, at.y), p.value, value(at.x + 1, at.y));
    const double dy = peak_offset(value(at.x, at.y - 1), p.value, value(at.x, at.y + 1));
    const int ix = at.x > w / 2 ? at.x - w : at.x, iy = at.y > h / 2 ? at.y - h : at.y;
    p.shift_px = {ix + dx, iy + dy};
    return p;
}

}  // namespace disstab
