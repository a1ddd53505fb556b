// Reference paths for the planner benches: Gaussian-weighted averages of the
// raw camera path over a window of `back` past and `ahead` future frames.
// Not a product smoother: rows of bench/smoother-tradeoff that the planners
// are held against (docs/smoothing.md, "Measured trade-off").
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "disstab/rigid_transform.hpp"

namespace disstab::bench {

/// What the window does where the clip has fewer than back / ahead frames.
enum class WindowEdge {
    /// Shrink both sides to the shorter one, so the window stays centred (a
    /// constant pan passes exactly, as src/smoothing's moving average does).
    Symmetric,
    /// Keep the frames there are and renormalise the weights (vid.stab's
    /// cameraPathGaussian; the only choice for a one-sided window).
    Renormalise,
};

/// Weight of a frame d frames away: exp(-d^2 / (2 sigma^2)); sigma <= 0 is a
/// boxcar.
inline double gaussian_weight(int d, double sigma) {
    return sigma > 0 ? std::exp(-double(d) * d / (2.0 * sigma * sigma)) : 1.0;
}

/// out[t] = sum_d w(d) raw[t+d] / sum_d w(d) over d = -back..ahead, per
/// component (x, y, angle), as every averaging smoother of the field does
/// for small angles.
inline std::vector<RigidTransform> gaussian_path(const std::vector<RigidTransform>& raw,
                                                 double sigma, int back, int ahead,
                                                 WindowEdge edge) {
    const int n = int(raw.size());
    std::vector<RigidTransform> out(raw.size());
    for (int t = 0; t < n; ++t) {
        int lo = std::min(back, t), hi = std::min(ahead, n - 1 - t);
        if (edge == WindowEdge::Symmetric && back > 0 && ahead > 0) lo = hi = std::min(lo, hi);
        double sw = 0, sx = 0, sy = 0, sa = 0;
        for (int d = -lo; d <= hi; ++d) {
            const double w = gaussian_weight(d, sigma);
            sw += w;
            sx += w * raw[t + d].dx_px;
            sy += w * raw[t + d].dy_px;
            sa += w * raw[t + d].angle_rad;
        }
        out[t] = {sx / sw, sy / sw, sa / sw};
    }
    return out;
}

/// vid.stab's default smoothing (vidstabtransform smoothing=15): weights
/// exp(-d^2 / (smoothing/2)^2) over +-smoothing frames, i.e. a Gaussian of
/// sigma = smoothing / (2 sqrt 2) = 5.3 frames, renormalised at the ends
/// (vid.stab transform.c, cameraPathGaussian).
inline double vidstab_sigma(int smoothing) {
    return smoothing / (2.0 * std::sqrt(2.0));
}

}  // namespace disstab::bench
