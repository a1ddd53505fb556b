#include "plan/fast_move.hpp"

#include <cmath>

namespace disstab {

double corner_motion_px(const RigidTransform& from, const RigidTransform& to,
                        double half_diagonal_px) {
    const RigidTransform m = compose(to, inverse(from));
    return std::hypot(m.dx_px, m.dy_px) + std::fabs(m.angle_rad) * half_diagonal_px;
}

bool is_fast_move(double motion_px, double typical_motion_px, double margin_px,
                  const PlannerOptions& options) {
    return options.fast_move_factor > 0 && typical_motion_px > 0 &&
           motion_px > options.fast_move_factor * typical_motion_px &&
           motion_px > options.fast_move_budget_share * margin_px;
}

bool is_fast_move_ramp(double motion_px, double typical_motion_px, double margin_px,
                       const PlannerOptions& options) {
    PlannerOptions ramp = options;
    ramp.fast_move_factor *= options.fast_move_ramp_share;
    return is_fast_move(motion_px, typical_motion_px, margin_px, ramp);
}

}  // namespace disstab
