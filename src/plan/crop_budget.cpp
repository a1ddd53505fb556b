#include "plan/crop_budget.hpp"

#include <algorithm>
#include <cmath>

namespace disstab {

CropBudget CropBudget::for_frame(double fraction, cv::Size size) {
    CropBudget b;
    const double ex = std::max(0.0, (size.width - 1) * 0.5),
                 ey = std::max(0.0, (size.height - 1) * 0.5);
    if (!(fraction > 0.0) || !(ex > 0 && ey > 0)) return b;  // no budget, or no frame size yet
    const double f = std::min(fraction, 0.9);
    b.limited = true;
    b.margin_x_px = f * ex;
    b.margin_y_px = f * ey;
    b.lever_x_px = ey;
    b.lever_y_px = ex;
    return b;
}

double CropBudget::max_angle_rad() const {
    if (!limited) return HUGE_VAL;
    const double ax = lever_x_px > 0 ? margin_x_px / lever_x_px : HUGE_VAL;
    const double ay = lever_y_px > 0 ? margin_y_px / lever_y_px : HUGE_VAL;
    return std::min(ax, ay);
}

double CropBudget::room_x_px(double angle_rad) const {
    if (!limited) return HUGE_VAL;
    return std::max(0.0, margin_x_px - std::fabs(angle_rad) * lever_x_px);
}

double CropBudget::room_y_px(double angle_rad) const {
    if (!limited) return HUGE_VAL;
    return std::max(0.0, margin_y_px - std::fabs(angle_rad) * lever_y_px);
}

bool CropBudget::holds(const RigidTransform& c) const {
    if (!limited) return true;
    const double a = std::fabs(c.angle_rad);
    return std::fabs(c.dx_px) + a * lever_x_px <= margin_x_px + 1e-9 &&
           std::fabs(c.dy_px) + a * lever_y_px <= margin_y_px + 1e-9;
}

// The angle's weight against the translation's where a correction must give
// way (clamp_correction()). With the angle kept first (an infinite weight)
// every pixel over the budget came out of the translation, however much a
// smaller turn would have saved; weighted as the corners move (1), the clamp
// leaves the least corner error per frame, but it takes the turn's
// correction, which is shake, to make room for a pan's lag, which is slow
// and not seen as shake. At 4 the pan is unchanged. True paths
// (bench/smoother-tradeoff, mean of seeds 1-8), angle first -> 4 (-> 1):
// strong-shake 4.75 -> 4.42 (4.13) px at lookahead 0, 4.33 -> 4.17 (4.02)
// two-pass; extreme-shake 3.75 -> 3.44 (3.24) and 3.13 -> 2.85 (2.65);
// pan 2.51 -> 2.52 (2.61) at lookahead 0 (within 0.03 at each of seeds
// 1-12 against 0.04-0.08 with 1); the other six profiles identical.
constexpr double kAngleWeight = 4.0;

// The correction inside the budget nearest to c: it minimises
//     (dx - c.dx)^2 + (dy - c.dy)^2 + kAngleWeight * r^2 (angle - c.angle)^2,
// r the half-diagonal (the corners' lever), over the budget's two
// conditions. For a given |angle| the best translations are c's clamped to
// the room it leaves, so the cost is a convex, piecewise quadratic function
// of |angle| alone (knees where x or y starts to need clamping); its
// minimum is at a knee, an end, or a piece's stationary point, and each of
// those is tried. The signs of c are kept.
RigidTransform clamp_correction(const RigidTransform& c, const CropBudget& budget) {
    if (!budget.limited) return c;
    const double x0 = std::fabs(c.dx_px), y0 = std::fabs(c.dy_px), a0 = std::fabs(c.angle_rad);
    const double lx = budget.lever_x_px, ly = budget.lever_y_px;
    const double mx = budget.margin_x_px, my = budget.margin_y_px;
    const double w = kAngleWeight * (lx * lx + ly * ly);
    const double top = std::min(a0, budget.max_angle_rad());
    auto cost = [&](double a) {
        const double ex = std::max(0.0, x0 - (mx - lx * a));
        const double ey = std::max(0.0, y0 - (my - ly * a));
        return w * (a - a0) * (a - a0) + ex * ex + ey * ey;
    };
    double candidates[8];
    int n = 0;
    candidates[n++] = 0.0;
    candidates[n++] = top;
    if (lx > 0) candidates[n++] = (mx - x0) / lx;
    if (ly > 0) candidates[n++] = (my - y0) / ly;
    for (int clamped = 0; clamped < 4; ++clamped) {  // which of x, y the piece clamps
        double num = w * a0, den = w;
        if (clamped & 1) num += lx * (mx - x0), den += lx * lx;
        if (clamped & 2) num += ly * (my - y0), den += ly * ly;
        candidates[n++] = num / den;
    }
    double best = 0.0, best_cost = HUGE_VAL;
    for (int k = 0; k < n; ++k) {
        const double a = std::clamp(candidates[k], 0.0, top);
        const double v = cost(a);
        if (v < best_cost) best_cost = v, best = a;
    }
    RigidTransform out;
    out.angle_rad = std::copysign(best, c.angle_rad);
    out.dx_px = std::copysign(std::min(x0, std::max(0.0, mx - lx * best)), c.dx_px);
    out.dy_px = std::copysign(std::min(y0, std::max(0.0, my - ly * best)), c.dy_px);
    return out;
}

RigidTransform within_budget(const RigidTransform& smoothed, const RigidTransform& raw,
                             const CropBudget& budget) {
    if (!budget.limited) return smoothed;
    const RigidTransform correction = compose(smoothed, inverse(raw));
    if (budget.holds(correction)) return smoothed;
    // Clamp a little inside, so that rounding in the composition back to a
    // path cannot leave the result a hair outside.
    CropBudget inner = budget;
    inner.margin_x_px = std::max(0.0, budget.margin_x_px - 1e-6);
    inner.margin_y_px = std::max(0.0, budget.margin_y_px - 1e-6);
    return compose(clamp_correction(correction, inner), raw);
}

}  // namespace disstab
