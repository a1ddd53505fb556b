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

/// The committed output path just before the run (oldest first, up to 3
/// frames), per component: angle, x, y.
struct PlanHistory {
    std::array<std::vector<double>, 3> values;
    void add(const RigidTransform& committed);
    void clear();
};

PathWeights path_weights(const PlannerOptions& options);

/// The output path for frames raw[0..n): raw[k] their raw path (measured or
/// predicted), keep[k] in (0, 1] the share of the budget frame k may use
/// (predicted frames get less: their raw path is a guess). warm (optional,
/// updated): the previous plans per component, aligned with raw[0].
/// The plan works inside `budget` scaled by keep[k] and by
/// options.plan_budget_slack; every returned frame's correction is then
/// clamped into `budget` itself.
std::vector<RigidTransform> plan_window(const std::vector<RigidTransform>& raw,
                                        const std::vector<double>& keep, const PlanHistory& history,
                                        const PlannerOptions& options, const CropBudget& budget,
                                        std::array<PathSolution, 3>* warm = nullptr);

}  // namespace disstab
