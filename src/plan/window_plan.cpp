#include "plan/window_plan.hpp"

#include <algorithm>
#include <cmath>

#include "plan/fast_move.hpp"

namespace disstab {

PathWeights path_weights(const PlannerOptions& o) {
    PathWeights w;
    w.follow = o.follow_weight;
    w.velocity = o.velocity_weight;
    w.acceleration = o.acceleration_weight;
    w.jerk = o.jerk_weight;
    return w;
}

namespace {

// The follow term's factor per frame: fast_move_follow_scale on both frames
// of each fast move (src/plan/fast_move.hpp), 1 elsewhere; empty if there is
// none. Pulled hard to the raw path there, the plan turns into and out of
// the move as sharply as the camera did, and spends the frames around it
// easing its offset from the raw path in and out. bench/smoother-tradeoff's
// whip-pan, true jitter against the input's 2.88 px: 2.22 -> 1.19 at 15
// frames of look-ahead, 3.42 -> 1.18 at 30, 3.33 -> 0.92 two-pass (mean of
// seeds 1-8: 2.67 -> 1.75, 3.70 -> 1.42, 3.64 -> 1.29); no other profile
// changes on any of those seeds (docs/smoothing.md). The typical motion is
// the window's median: in a steady pan every frame moves alike, and none is
// a fast move.
std::vector<double> fast_move_follow_scale(const std::vector<RigidTransform>& raw,
                                           const PlannerOptions& options,
                                           const CropBudget& budget) {
    const std::size_t n = raw.size();
    if (!(options.fast_move_follow_scale > 0) || !budget.limited || n < 3) return {};
    const double half_diagonal = std::hypot(budget.lever_x_px, budget.lever_y_px);
    std::vector<double> motion(n, 0.0);
    for (std::size_t k = 1; k < n; ++k)
        motion[k] = corner_motion_px(raw[k - 1], raw[k], half_diagonal);
    std::vector<double> sorted(motion.begin() + 1, motion.end());
    const auto mid = sorted.begin() + std::ptrdiff_t(sorted.size() / 2);
    std::nth_element(sorted.begin(), mid, sorted.end());
    const double margin = std::min(budget.margin_x_px, budget.margin_y_px);
    std::vector<double> scale;
    for (std::size_t k = 1; k < n; ++k)
        if (is_fast_move(motion[k], *mid, margin, options)) {
            if (scale.empty()) scale.assign(n, 1.0);
            scale[k - 1] = scale[k] = options.fast_move_follow_scale;
        }
    return scale;
}

}  // namespace

std::vector<RigidTransform> plan_window(const std::vector<RigidTransform>& raw,
                                        const PlannerOptions& options, const CropBudget& budget,
                                        std::array<PathSolution, 3>* warm) {
    const std::size_t n = raw.size();
    std::vector<RigidTransform> out(n);
    if (n == 0) return out;
    PathProblem pb;
    pb.weights = path_weights(options);
    pb.ref.resize(n);
    pb.lo.resize(n);
    pb.hi.resize(n);
    // The angle's Huber threshold: the pixel one at the corners' lever.
    const double lever = std::max({budget.lever_x_px, budget.lever_y_px, 1.0});
    auto solve = [&](int component) {
        pb.weights.acceleration_scale.clear();
        PathSolution* w = warm ? &(*warm)[std::size_t(component)] : nullptr;
        PathSolution s = solve_path(pb, w);
        const double delta = options.acceleration_huber_px / (component == 0 ? lever : 1.0);
        if (delta > 0 && pb.weights.acceleration > 0) {
            // Iteratively reweighted least squares (Huber's M-estimation
            // weights): a row whose second difference exceeds delta gets
            // the weight delta / |D2 p|, so its cost is linear in |D2 p|,
            // as the L1 paths of Grundmann, Kwatra and Essa (CVPR 2011) are.
            for (int it = 0; it < options.huber_iterations; ++it) {
                pb.weights.acceleration_scale.assign(n, 1.0);
                for (std::size_t k = 2; k < n; ++k) {
                    const double a = std::fabs(s.path[k] - 2 * s.path[k - 1] + s.path[k - 2]);
                    if (a > delta) pb.weights.acceleration_scale[k] = delta / a;
                }
                s = solve_path(pb, &s);
            }
        }
        if (w) *w = s;
        return s.path;
    };

    // The plan's bounds are the budget widened by plan_budget_slack, and
    // its result is then clamped into the budget itself (below). Where the
    // budget binds (strong shake), hard bounds in the plan bend the path
    // over the frames around each contact to meet them smoothly, and that
    // bend is shake to a viewer; planned with room and clamped, the path
    // deviates only on the frames that would leave the budget (strong-shake
    // at 15 frames of look-ahead: 3.83 -> 3.29 px true jitter at slack 2,
    // two-pass 3.36 -> 2.10; no change where the budget does not bind).
    const double slack = std::max(1.0, options.plan_budget_slack);

    pb.weights.follow_scale = fast_move_follow_scale(raw, options, budget);

    // The angle: within its share of the budget around the raw angle.
    const double max_angle =
        budget.limited ? std::clamp(options.angle_share, 0.0, 1.0) * budget.max_angle_rad()
                       : HUGE_VAL;
    for (std::size_t k = 0; k < n; ++k) {
        const double half = max_angle * slack;
        pb.ref[k] = raw[k].angle_rad;
        pb.lo[k] = raw[k].angle_rad - half;
        pb.hi[k] = raw[k].angle_rad + half;
    }
    const std::vector<double> angle = solve(0);

    // x and y: the correction's translation is U - R(angle - raw angle) T,
    // so the path's translation U lies within the room around R(...) T.
    std::vector<cv::Point2d> centre(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double a = angle[k] - raw[k].angle_rad;
        const double cs = std::cos(a), sn = std::sin(a);
        centre[k] = {cs * raw[k].dx_px - sn * raw[k].dy_px, sn * raw[k].dx_px + cs * raw[k].dy_px};
    }
    for (int component = 1; component <= 2; ++component) {
        for (std::size_t k = 0; k < n; ++k) {
            const double a = angle[k] - raw[k].angle_rad;
            const double c = component == 1 ? centre[k].x : centre[k].y;
            const double room =
                (component == 1 ? budget.room_x_px(a) : budget.room_y_px(a)) * slack;
            pb.ref[k] = c;
            pb.lo[k] = c - room;
            pb.hi[k] = c + room;
        }
        const std::vector<double> p = solve(component);
        for (std::size_t k = 0; k < n; ++k) (component == 1 ? out[k].dx_px : out[k].dy_px) = p[k];
    }
    for (std::size_t k = 0; k < n; ++k) {
        out[k].angle_rad = angle[k];
        out[k] = within_budget(out[k], raw[k], budget);
    }
    return out;
}

}  // namespace disstab
