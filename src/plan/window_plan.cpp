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

// The fast moves of the window (src/plan/fast_move.hpp), per motion k (from
// frame k-1 to k), with their ramps; empty if there is none. The typical
// motion is the window's median: in a steady pan every frame moves alike,
// and none is a fast move.
std::vector<char> fast_move_motions(const std::vector<RigidTransform>& raw,
                                    const PlannerOptions& options, const CropBudget& budget) {
    const std::size_t n = raw.size();
    if (!(options.fast_move_factor > 0) || !budget.limited || n < 3) return {};
    const double half_diagonal = std::hypot(budget.lever_x_px, budget.lever_y_px);
    std::vector<double> motion(n, 0.0);
    for (std::size_t k = 1; k < n; ++k)
        motion[k] = corner_motion_px(raw[k - 1], raw[k], half_diagonal);
    std::vector<double> sorted(motion.begin() + 1, motion.end());
    const auto mid = sorted.begin() + std::ptrdiff_t(sorted.size() / 2);
    std::nth_element(sorted.begin(), mid, sorted.end());
    const double margin = std::min(budget.margin_x_px, budget.margin_y_px);
    std::vector<char> in_move(n, 0);
    bool any = false;
    for (std::size_t k = 1; k < n; ++k) {
        in_move[k] = is_fast_move(motion[k], *mid, margin, options);
        any = any || in_move[k];
    }
    if (!any) return {};
    // The move's ramps: the motions next to it, outwards, while they pass
    // the ramp test.
    auto ramp = [&](std::size_t k) { return is_fast_move_ramp(motion[k], *mid, margin, options); };
    for (std::size_t k = 2; k < n; ++k)
        if (!in_move[k] && in_move[k - 1] && ramp(k)) in_move[k] = 1;
    for (std::size_t k = n - 1; k-- > 1;)
        if (!in_move[k] && in_move[k + 1] && ramp(k)) in_move[k] = 1;
    return in_move;
}

// A fast move of at most fast_move_jump_frames motions is a jump: a jolt
// over a frame or two, a cut, or a wrong estimate that passed the
// confidence test (drone_chase_indoor, frame 9: -21 px and 2.4 degrees
// at confidence 0.15 between two nearly equal frames). No smooth path
// crosses it inside the budget: pulled towards both sides, the plan swung
// the correction from one edge of the budget to the other over the ten
// frames before it and jumped back (output acceleration 8.2 px/frame^2
// over the first 30 frames against the input's 0.84). The plan therefore
// sees the path with the jump taken out, and the correction it plans is
// applied across it unchanged, as the causal gimbal holds its correction
// through a fast move. Marks those motions, and clears them from in_move.
std::vector<char> take_jumps(std::vector<char>& in_move, const PlannerOptions& options) {
    std::vector<char> jump(in_move.size(), 0);
    for (std::size_t k = 1; k < in_move.size();) {
        if (!in_move[k]) {
            ++k;
            continue;
        }
        std::size_t end = k;
        while (end < in_move.size() && in_move[end]) ++end;
        // A run at either end of the window may go on beyond it: not a
        // jump until the window shows where it ends.
        const bool bounded = k > 1 && end < in_move.size();
        if (bounded && end - k <= std::size_t(std::max(0, options.fast_move_jump_frames)))
            for (std::size_t j = k; j < end; ++j) jump[j] = 1, in_move[j] = 0;
        k = end;
    }
    return jump;
}

// The follow term's factor per frame: fast_move_follow_scale on both frames
// of each fast move's motion, 1 elsewhere; empty if there is none. Pulled
// hard to the raw path there, the plan turns into and out of the move as
// sharply as the camera did, and spends the frames around it easing its
// offset from the raw path in and out. bench/smoother-tradeoff's whip-pan,
// true jitter against the input's 2.88 px: 2.22 -> 1.19 at 15 frames of
// look-ahead, 3.42 -> 1.18 at 30, 3.33 -> 0.92 two-pass (mean of seeds
// 1-8: 2.67 -> 1.75, 3.70 -> 1.42, 3.64 -> 1.29); no other profile changes
// on any of those seeds (docs/smoothing.md).
std::vector<double> fast_move_follow_scale(const std::vector<char>& in_move,
                                           const PlannerOptions& options) {
    if (!(options.fast_move_follow_scale > 0) ||
        std::find(in_move.begin(), in_move.end(), 1) == in_move.end())
        return {};
    std::vector<double> scale(in_move.size(), 1.0);
    for (std::size_t k = 1; k < in_move.size(); ++k)
        if (in_move[k]) scale[k - 1] = scale[k] = options.fast_move_follow_scale;
    return scale;
}

}  // namespace

std::vector<RigidTransform> plan_window(const std::vector<RigidTransform>& camera,
                                        const PlannerOptions& options, const CropBudget& budget,
                                        std::array<PathSolution, 3>* warm) {
    const std::size_t n = camera.size();
    std::vector<RigidTransform> out(n);
    if (n == 0) return out;
    // The raw path the plan sees: the camera's with its jumps taken out
    // (take_jumps()); each frame's correction is then carried over to the
    // camera's own path.
    std::vector<char> in_move = fast_move_motions(camera, options, budget);
    const std::vector<char> jump = take_jumps(in_move, options);
    std::vector<RigidTransform> planned_raw;
    if (std::find(jump.begin(), jump.end(), 1) != jump.end()) {
        planned_raw.resize(n);
        RigidTransform removed{};
        planned_raw[0] = camera[0];
        for (std::size_t k = 1; k < n; ++k) {
            if (jump[k]) {
                removed.dx_px += camera[k].dx_px - camera[k - 1].dx_px;
                removed.dy_px += camera[k].dy_px - camera[k - 1].dy_px;
                removed.angle_rad += camera[k].angle_rad - camera[k - 1].angle_rad;
            }
            planned_raw[k] = {camera[k].dx_px - removed.dx_px, camera[k].dy_px - removed.dy_px,
                              camera[k].angle_rad - removed.angle_rad};
        }
    }
    const std::vector<RigidTransform>& raw = planned_raw.empty() ? camera : planned_raw;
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

    pb.weights.follow_scale = fast_move_follow_scale(in_move, options);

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
        if (!planned_raw.empty()) out[k] = compose(compose(out[k], inverse(raw[k])), camera[k]);
        out[k] = within_budget(out[k], camera[k], budget);
    }
    return out;
}

}  // namespace disstab
