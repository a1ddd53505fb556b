// One plan of the output path over a run of frames: the angle first, then x
// and y inside the room the planned angle leaves in the crop budget (the
// budget's linear form is exact once the angle is known, so the three
// components are planned independently and the result still holds it).
#pragma once

#include <array>
#include <vector>

#include "disstab/config.hpp"
#include "disstab/rigid_transform.hpp"
#include "plan/crop_budget.hpp"
#include "plan/path_qp.hpp"

namespace disstab {

PathWeights path_weights(const PlannerOptions& options);

/// The output path for frames raw[0..n), raw[k] their raw path. warm
/// (optional, updated): the previous plans per component, aligned with
/// raw[0]. The plan works inside `budget` scaled by
/// options.plan_budget_slack; every returned frame's correction is then
/// clamped into `budget` itself.
std::vector<RigidTransform> plan_window(const std::vector<RigidTransform>& raw,
                                        const PlannerOptions& options, const CropBudget& budget,
                                        std::array<PathSolution, 3>* warm = nullptr);

}  // namespace disstab
