// The crop budget: how far a correction may move the frame before the
// output rectangle (the frame shrunk by the budget about its centre) is no
// longer covered by picture. Every planner keeps its corrections inside it,
// so border=crop, zoomed by 1 / (1 - budget), never shows black.
#pragma once

#include <opencv2/core.hpp>

#include "disstab/rigid_transform.hpp"

namespace disstab {

/// With a budget b the output shows the central (1 - b) of each side of the
/// frame. A correction (dx, dy, angle) about the centre keeps that rectangle
/// covered when
///     |dx| + |angle| * lever_x_px <= margin_x_px,
///     |dy| + |angle| * lever_y_px <= margin_y_px,
/// with margin = b * e (e: centre to the centres of the edge pixels, per
/// axis) and the levers e_y (for x) and e_x (for y). It is sufficient, not
/// necessary: the source of an output corner d is R^-1 (d - t), whose x is
/// at most e_x (1 - b) + |dx| + |sin a| (e_y (1 - b) + |dy|) <= e_x when the
/// two conditions hold (|dy| <= margin_y). Linear in the correction, so a
/// planner can hold it as a bound on each component.
struct CropBudget {
    double margin_x_px = 0.0;
    double margin_y_px = 0.0;
    double lever_x_px = 0.0;  ///< x movement of the output corners per radian
    double lever_y_px = 0.0;  ///< y movement per radian
    bool limited = false;     ///< false: no budget (every correction allowed)

    /// fraction <= 0, or an empty size: unlimited. Fractions are capped at 0.9.
    static CropBudget for_frame(double fraction, cv::Size size);

    /// The largest |angle| of a correction with no translation left.
    double max_angle_rad() const;
    /// How much translation is left in x and y once the correction turns by angle_rad.
    double room_x_px(double angle_rad) const;
    double room_y_px(double angle_rad) const;
    /// Whether `correction` satisfies the two conditions (to 1e-9 px).
    bool holds(const RigidTransform& correction) const;
};

/// The correction clamped into the budget: the one inside it nearest to
/// `correction` as the frame's corners see it, the angle's share of the
/// difference weighted 4x (crop_budget.cpp); unchanged when inside.
RigidTransform clamp_correction(const RigidTransform& correction, const CropBudget& budget);

/// The smoothed path of a frame moved, if needed, so that the correction it
/// implies (smoothed o raw^-1) is inside the budget: the nearest such path
/// in the clamp's sense. Unchanged (bit for bit) when already inside.
RigidTransform within_budget(const RigidTransform& smoothed, const RigidTransform& raw,
                             const CropBudget& budget);

}  // namespace disstab
