// A fast move: a whip pan, a sudden yaw. A frame-to-frame motion of the
// frame's corners far above the typical one and a large share of the crop
// budget's margin. No path inside the budget can smooth such a move: the
// margin is about one frame of it. A causal average that lags it hits the
// budget's edge and the view jumps by the whole margin; a look-ahead plan
// that rounds its start and end leaves the view up to half the margin off
// the intended one for several frames, which is shake to a viewer (and to
// the true-jitter measure, a +-15-frame high-pass of the output against the
// intended view). Both planners therefore let such a move through: the
// causal gimbal holds its correction (causal_gimbal.cpp), the window plan
// pins its path to the raw one there (window_plan.cpp).
#pragma once

#include "disstab/config.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab {

/// The largest displacement of a corner between two raw camera paths, px:
/// the translation plus the rotation at the half-diagonal.
double corner_motion_px(const RigidTransform& from, const RigidTransform& to,
                        double half_diagonal_px);

/// Whether a frame-to-frame corner motion is a fast move, given the typical
/// one (a median of recent motions) and the budget's smaller margin.
bool is_fast_move(double motion_px, double typical_motion_px, double margin_px,
                  const PlannerOptions& options);

}  // namespace disstab
