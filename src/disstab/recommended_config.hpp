#pragma once

#include "disstab/config.hpp"

namespace disstab {

/// The settings the disstab element starts from (its property defaults):
/// the crop-budget planner (smoother=planner: at lookahead 0 the causal
/// gimbal of src/plan/causal_gimbal.hpp, no latency) inside an 8% crop
/// budget, and a crop border that zooms by exactly 1 / (1 - budget), so the
/// default output shows no black border and stays inside the budget on
/// every frame. 8%: the smallest budget at which the causal gimbal meets the
/// 1.25x-vid.stab target on the generated profiles (docs/smoothing.md,
/// "Causal plans"); vid.stab's optzoom takes 3-7% on the same profiles.
///
/// StabilizerConfig{} keeps the neutral settings (Kalman, no budget, black
/// border) that the core's tests are written against.
StabilizerConfig recommended_config();

}  // namespace disstab
