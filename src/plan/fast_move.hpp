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

/// Whether a motion next to a fast move belongs to it: its ramp, the frames
/// where the move speeds up or slows down. The same test at
/// fast_move_ramp_share of the factor. A whip pan's first frame can miss
/// the full factor by a fraction of a pixel (bench/smoother-tradeoff's
/// whip-pan, seed 7: 19.98 px against 6 x 3.44), and the window plan then
/// rounded the move's start. Pinned with it, the whip-pan's true jitter
/// over seeds 1-8 falls from 1.75 to 1.43 px at 15 frames of look-ahead,
/// 1.42 to 0.99 at 30 and 1.29 to 0.86 two-pass, and no other profile
/// changes (docs/smoothing.md). Only motions next to a fast move are
/// tested, so a lone jolt is still smoothed. The causal gimbal cannot pin a
/// ramp before the move (it is out before the move is seen, and holding the
/// correction from before it cost real footage more than it gave); it counts
/// a ramp motion as fast after a fast one, and where it and the motion
/// before it go the same way and together pass the full test
/// (causal_gimbal.cpp).
bool is_fast_move_ramp(double motion_px, double typical_motion_px, double margin_px,
                       const PlannerOptions& options);

}  // namespace disstab
