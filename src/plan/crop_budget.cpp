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

RigidTransform clamp_correction(const RigidTransform& c, const CropBudget& budget) {
    if (!budget.limited) return c;
    RigidTransform out;
    const double amax = budget.max_angle_rad();
    out.angle_rad = std::clamp(c.angle_rad, -amax, amax);
    const double rx = budget.room_x_px(out.angle_rad), ry = budget.room_y_px(out.angle_rad);
    out.dx_px = std::clamp(c.dx_px, -rx, rx);
    out.dy_px = std::clamp(c.dy_px, -ry, ry);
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
