// Sub-pixel offset of a correlation peak from three samples, shared by
// method=phase (src/estimators/phase_correlation_estimator.cpp) and the
// border ring's check (src/trust/border_probe.cpp).
#pragma once

#include <algorithm>
#include <cmath>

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

}  // namespace disstab
