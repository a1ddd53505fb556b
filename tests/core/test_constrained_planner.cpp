// smoother=planner (src/plan/constrained_planner.hpp) and the budget
// clamp of the other smoothers, on known true camera paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "disstab/factory.hpp"
#include "path_metrics.hpp"
#include "plan/constrained_planner.hpp"
#include "plan/crop_budget.hpp"
#include "plan/fast_move.hpp"
#include "plan/window_plan.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;

namespace {

const cv::Size kSize(640, 480);

std::vector<RigidTransform> run(TrajectorySmoother& s, const std::vector<RigidTransform>& raw,
                                int* max_held = nullptr) {
    std::vector<RigidTransform> out;
    s.set_frame_size(kSize);
    for (std::size_t i = 0; i < raw.size(); ++i) {
        s.push(raw[i]);
        while (auto r = s.pop_smoothed()) out.push_back(*r);
        if (max_held) *max_held = std::max(*max_held, int(i + 1 - out.size()));
    }
    s.drain();
    while (auto r = s.pop_smoothed()) out.push_back(*r);
    return out;
}

// The raw path a stabilizer measures from true camera poses.
std::vector<RigidTransform> raw_path(const std::vector<RigidTransform>& poses) {
    std::vector<RigidTransform> raw;
    for (const auto& p : poses) raw.push_back(compose(p, inverse(poses.front())));
    return raw;
}

// High-pass RMS (+-15 frames) of the output path's frame corners relative to
// the intended path: the true residual jitter of docs/metrics.md.
double true_jitter(const std::vector<RigidTransform>& out, const std::vector<RigidTransform>& poses,
                   const std::vector<RigidTransform>& intended) {
    const double ex = (kSize.width - 1) * 0.5, ey = (kSize.height - 1) * 0.5;
    double total = 0;
    for (const cv::Point2d corner :
         {cv::Point2d(-ex, -ey), cv::Point2d(ex, -ey), cv::Point2d(-ex, ey), cv::Point2d(ex, ey)}) {
        std::vector<double> x, y;
        for (std::size_t i = 0; i < out.size(); ++i) {
            const RigidTransform d = compose(out[i], compose(poses.front(), inverse(intended[i])));
            const cv::Point2d q = apply(d, corner, {0, 0});
            x.push_back(q.x);
            y.push_back(q.y);
        }
        total += std::pow(test::high_pass_rms(x, 15), 2) + std::pow(test::high_pass_rms(y, 15), 2);
    }
    return std::sqrt(total / 4);
}

// A centred Gaussian (sigma = L) over +-L frames, the window shrinking
// symmetrically at the ends: the reference smoother of each look-ahead.
std::vector<RigidTransform> centred_gaussian(const std::vector<RigidTransform>& raw, int l) {
    const int n = int(raw.size());
    std::vector<RigidTransform> out(raw.size());
    for (int i = 0; i < n; ++i) {
        const int r = std::min({l, i, n - 1 - i});
        double w = 0, x = 0, y = 0, a = 0;
        for (int j = i - r; j <= i + r; ++j) {
            const double g = std::exp(-0.5 * std::pow(double(j - i) / l, 2));
            w += g, x += g * raw[j].dx_px, y += g * raw[j].dy_px, a += g * raw[j].angle_rad;
        }
        out[i] = {x / w, y / w, a / w};
    }
    return out;
}

synth::ShakeProfile handheld() {
    synth::ShakeProfile p;
    p.jitter_px = 2.5;
    p.jitter_deg = 0.35;
    p.correlation_frames = 3.0;
    p.vibration_hz = 1.8;
    p.vibration_px = {1.0, 3.5};
    p.vibration_deg = 0.3;
    p.pan_px_per_frame = {0.6, 0.0};
    p.sway_px = 12.0;
    p.sway_period_frames = 150.0;
    p.seed = 7926;
    return p;
}

StabilizerConfig planner_config(int lookahead, double budget) {
    StabilizerConfig c;
    c.smoother = SmootherKind::Planner;
    c.lookahead_frames = lookahead;
    c.border.crop_budget = budget;
    return c;
}

// The path smoother=planner gives `raw` inside an 8% budget at `lookahead`
// (-1: the whole-path plan of two-pass), its options changed by `tweak`.
template <class Tweak>
std::vector<RigidTransform> plan_path(const std::vector<RigidTransform>& raw, int lookahead,
                                      const Tweak& tweak) {
    StabilizerConfig c = planner_config(std::max(lookahead, 0), 0.08);
    tweak(c.planner);
    if (lookahead < 0) return plan_recorded_path(raw, c.planner, 0.08, kSize);
    auto s = make_smoother(c);
    return run(*s, raw);
}

}  // namespace

TEST(ConstrainedPlanner, LookaheadIsTheDelay) {
    for (int l : {0, 1, 15, 30}) {
        auto s = make_smoother(planner_config(l, 0.08));
        EXPECT_EQ(s->lookahead_frames(), l);
        int held = 0;
        const auto out = run(*s, std::vector<RigidTransform>(100), &held);
        EXPECT_EQ(held, l);
        EXPECT_EQ(out.size(), 100u);  // pops == pushes after drain
    }
}

TEST(ConstrainedPlanner, FollowsAConstantPanWithoutDrift) {
    std::vector<RigidTransform> pan;
    for (int i = 0; i < 300; ++i) pan.push_back({2.5 * i, -1.0 * i, 0.0005 * i});
    // Causal (CausalGimbal) the output trails the pan by a constant offset
    // inside the budget, moving with it.
    {
        auto s = make_smoother(planner_config(0, 0.08));
        const auto out = run(*s, pan);
        const CropBudget budget = CropBudget::for_frame(0.08, kSize);
        for (int i = 150; i < 300; ++i) {
            // (the room at the edge shrinks a little as the angle grows)
            EXPECT_NEAR(out[i].dx_px - out[i - 1].dx_px, 2.5, 0.05) << "frame " << i;
            EXPECT_NEAR(out[i].dy_px - out[i - 1].dy_px, -1.0, 0.05) << "frame " << i;
            EXPECT_TRUE(budget.holds(compose(out[i], inverse(pan[i])))) << "frame " << i;
        }
    }
    for (int l : {15}) {
        auto s = make_smoother(planner_config(l, 0.08));
        const auto out = run(*s, pan);
        for (int i = 100; i < 300; ++i) {
            EXPECT_NEAR(out[i].dx_px, pan[i].dx_px, 0.05) << "L " << l << " frame " << i;
            EXPECT_NEAR(out[i].dy_px, pan[i].dy_px, 0.05) << "L " << l << " frame " << i;
            EXPECT_NEAR(out[i].angle_rad, pan[i].angle_rad, 1e-4) << "L " << l << " frame " << i;
        }
    }
}

TEST(ConstrainedPlanner, StaysInsideTheBudgetOnStrongShake) {
    synth::ShakeProfile p;
    p.jitter_px = 10.0;
    p.jitter_deg = 1.5;
    p.correlation_frames = 2.0;
    p.pan_px_per_frame = {0.5, 0.0};
    const auto raw = raw_path(synth::camera_path(p, 300));
    for (double b : {0.05, 0.1}) {
        const CropBudget budget = CropBudget::for_frame(b, kSize);
        for (int l : {0, 15, 30}) {
            auto s = make_smoother(planner_config(l, b));
            const auto out = run(*s, raw);
            ASSERT_EQ(out.size(), raw.size());
            for (std::size_t i = 0; i < raw.size(); ++i)
                EXPECT_TRUE(budget.holds(compose(out[i], inverse(raw[i]))))
                    << "b " << b << " L " << l << " frame " << i;
        }
        const auto whole = plan_recorded_path(raw, PlannerOptions{}, b, kSize);
        for (std::size_t i = 0; i < raw.size(); ++i)
            EXPECT_TRUE(budget.holds(compose(whole[i], inverse(raw[i]))));
    }
}

TEST(ConstrainedPlanner, FollowsAStepInVelocity) {
    // Still, then a 3 px/frame pan from frame 100: after the turn the output
    // moves with the pan and is never more than the budget's margin behind.
    // The causal plan (no look-ahead) trails the pan at the budget's edge.
    std::vector<RigidTransform> raw;
    for (int i = 0; i < 300; ++i) raw.push_back({i < 100 ? 0.0 : 3.0 * (i - 100), 0, 0});
    const CropBudget budget = CropBudget::for_frame(0.08, kSize);
    for (int l : {0, 15, 30}) {
        auto s = make_smoother(planner_config(l, 0.08));
        const auto out = run(*s, raw);
        for (int i = 0; i < 300; ++i)
            EXPECT_LE(std::fabs(out[i].dx_px - raw[i].dx_px), budget.margin_x_px + 1e-6);
        const double tolerance = l == 0 ? 0.5 : 0.05;
        for (int i = 200; i < 300; ++i)
            EXPECT_NEAR(out[i].dx_px - out[i - 1].dx_px, 3.0, tolerance)
                << "L " << l << " frame " << i;
        // The turn is gentler than the raw path's: no acceleration above the step's 3 px/frame^2.
        for (int i = 2; i < 300; ++i)
            EXPECT_LE(std::fabs(out[i].dx_px - 2 * out[i - 1].dx_px + out[i - 2].dx_px), 3.0 + 1e-6)
                << i;
    }
}

TEST(ConstrainedPlanner, SteadierThanTheCentredGaussianOfTheSameLookahead) {
    const synth::ShakeProfile p = handheld();
    const int n = 300;
    const auto poses = synth::camera_path(p, n);
    const auto intended = synth::intended_path(p, n);
    const auto raw = raw_path(poses);
    for (int l : {15, 30}) {
        const auto gauss = centred_gaussian(raw, l);
        // The Gaussian's crop: the largest margin its corrections use.
        double needed = 0;
        for (int i = 0; i < n; ++i) {
            const RigidTransform c = compose(gauss[i], inverse(raw[i]));
            const CropBudget unit = CropBudget::for_frame(1.0, kSize);
            needed = std::max(
                {needed,
                 (std::fabs(c.dx_px) + std::fabs(c.angle_rad) * unit.lever_x_px) / unit.margin_x_px,
                 (std::fabs(c.dy_px) + std::fabs(c.angle_rad) * unit.lever_y_px) /
                     unit.margin_y_px});
        }
        auto s = make_smoother(planner_config(l, needed));
        const double planner = true_jitter(run(*s, raw), poses, intended);
        const double reference = true_jitter(gauss, poses, intended);
        EXPECT_LT(planner, reference) << "L " << l << " budget " << needed;
    }
}

// The Huber penalty on acceleration (PlannerOptions::acceleration_huber_px,
// window_plan.cpp): a pan start under shake is a velocity step, which an
// L2 path rounds over tens of frames and the true jitter counts as shake;
// with the penalty the path turns close to the step. Against the same
// plan with the pure L2 penalty (threshold 0), on a shaky pan start and on
// a whip pan (24 px/frame for 16 frames), with look-ahead and two-pass.
TEST(ConstrainedPlanner, HuberPenaltyTurnsIntoAPanNearTheStep) {
    synth::ShakeProfile pan;
    pan.jitter_px = 2.0;
    pan.jitter_deg = 0.25;
    pan.correlation_frames = 2.0;
    pan.pan_px_per_frame = {3.0, 0.0};
    pan.pan_start_frame = 60;
    pan.seed = 4242;
    synth::ShakeProfile whip = pan;
    whip.pan_px_per_frame = {0.0, 0.0};
    whip.whip_start_frame = 80;
    whip.whip_px_per_frame = {24.0, 2.0};
    whip.whip_frames = 16;
    whip.whip_ramp_frames = 3;
    const int n = 240;
    for (const auto& [name, profile] : {std::pair{"pan", pan}, std::pair{"whip", whip}}) {
        const auto poses = synth::camera_path(profile, n);
        const auto intended = synth::intended_path(profile, n);
        const auto raw = raw_path(poses);
        for (int l : {15, 30, -1}) {  // -1: the recorded path (two-pass)
            auto plan = [&](double huber) {
                return plan_path(raw, l,
                                 [&](PlannerOptions& o) { o.acceleration_huber_px = huber; });
            };
            const double huber =
                true_jitter(plan(PlannerOptions{}.acceleration_huber_px), poses, intended);
            const double l2 = true_jitter(plan(0.0), poses, intended);
            EXPECT_LT(huber, 0.6 * l2) << name << " L " << l << ": " << huber << " vs " << l2;
        }
    }
}

TEST(ConstrainedPlanner, RecordedPathSteadierThanTheWindow) {
    const synth::ShakeProfile p = handheld();
    const int n = 300;
    const auto poses = synth::camera_path(p, n);
    const auto intended = synth::intended_path(p, n);
    const auto raw = raw_path(poses);
    auto s = make_smoother(planner_config(15, 0.08));
    const double windowed = true_jitter(run(*s, raw), poses, intended);
    const double whole =
        true_jitter(plan_recorded_path(raw, PlannerOptions{}, 0.08, kSize), poses, intended);
    EXPECT_LT(whole, windowed);
}

// lookahead 0: the one-sided Gaussian blend (src/plan/causal_gimbal.hpp) on
// the handheld shake leaves well under a third of the input's true jitter
// (0.20 of it on the profile bench/smoother-tradeoff uses), every correction
// inside the budget.
TEST(CausalGimbal, RemovesMostHandheldShakeInsideTheBudget) {
    const synth::ShakeProfile p = handheld();
    const auto poses = synth::camera_path(p, 300);
    const auto intended = synth::intended_path(p, 300);
    const auto raw = raw_path(poses);
    auto s = make_smoother(planner_config(0, 0.08));
    EXPECT_EQ(s->lookahead_frames(), 0);
    const auto out = run(*s, raw);
    ASSERT_EQ(out.size(), raw.size());
    const CropBudget budget = CropBudget::for_frame(0.08, kSize);
    for (std::size_t i = 0; i < out.size(); ++i)
        EXPECT_TRUE(budget.holds(compose(out[i], inverse(raw[i])))) << "frame " << i;
    const double input = true_jitter(raw, poses, intended);
    EXPECT_LT(true_jitter(out, poses, intended), 0.3 * input);
}

// The fast-move tests' paths: mild shake, the same with a whip pan (24
// px/frame for 16 frames from frame 80), and strong shake with a slow pan.
namespace {

struct FastMoveProfiles {
    synth::ShakeProfile mild, whip, strong;
};

FastMoveProfiles fast_move_profiles() {
    FastMoveProfiles p;
    p.mild.jitter_px = 2.0;
    p.mild.jitter_deg = 0.25;
    p.mild.correlation_frames = 2.0;
    p.mild.seed = 515;
    p.whip = p.mild;
    p.whip.whip_start_frame = 80;
    p.whip.whip_px_per_frame = {24.0, 2.0};
    p.whip.whip_frames = 16;
    p.whip.whip_ramp_frames = 3;
    p.strong = p.mild;
    p.strong.jitter_px = 10.0;
    p.strong.jitter_deg = 1.5;
    p.strong.pan_px_per_frame = {0.5, 0.0};
    return p;
}

struct WhipJitter {
    double input, with, without;
};

// True jitter on the whip path: the input's, and the plan's with its
// fast-move rule (`plan(raw, on)`) and without it (`plan(raw, 0)`); every
// frame of the first checked against the 8% budget.
template <class Plan>
WhipJitter whip_jitter(const synth::ShakeProfile& whip, int n, const Plan& plan, double on) {
    const auto poses = synth::camera_path(whip, n);
    const auto intended = synth::intended_path(whip, n);
    const auto raw = raw_path(poses);
    const auto out = plan(raw, on);
    EXPECT_EQ(out.size(), raw.size());
    const CropBudget budget = CropBudget::for_frame(0.08, kSize);
    for (std::size_t i = 0; i < std::min(out.size(), raw.size()); ++i)
        EXPECT_TRUE(budget.holds(compose(out[i], inverse(raw[i])))) << "frame " << i;
    return {true_jitter(raw, poses, intended), true_jitter(out, poses, intended),
            true_jitter(plan(raw, 0.0), poses, intended)};
}

// Mild and strong shake hold no fast move: their plans are the same to the
// bit with a fast-move rule (`plan(raw, on)`) and without it
// (`plan(raw, off)`).
template <class Plan>
void expect_same_without_fast_moves(const FastMoveProfiles& profiles, int n, const Plan& plan,
                                    double on, double off, int lookahead) {
    for (const auto& profile : {profiles.mild, profiles.strong}) {
        const auto raw = raw_path(synth::camera_path(profile, n));
        const auto a = plan(raw, on), b = plan(raw, off);
        for (std::size_t i = 0; i < raw.size(); ++i) {
            EXPECT_EQ(a[i].dx_px, b[i].dx_px) << lookahead << " frame " << i;
            EXPECT_EQ(a[i].angle_rad, b[i].angle_rad) << lookahead << " frame " << i;
        }
    }
}

}  // namespace

// A whip pan (24 px/frame for 16 frames) under mild shake: the causal
// gimbal cannot follow it, and clamped at the budget's edge its output
// jumps by the whole margin against the intended view (on this path it
// keeps 0.97 of the input's true jitter; 1.6x on bench/smoother-tradeoff's
// shorter whip-pan clip). Letting the fast move through with the
// correction held leaves 0.38 of it here; the same shake without the
// whip, and strong shake, never trigger it (the output is bit for bit the
// gimbal's without the fast-move rule).
TEST(CausalGimbal, LetsAFastMoveThroughAndNothingElse) {
    const FastMoveProfiles profiles = fast_move_profiles();
    const synth::ShakeProfile& whip = profiles.whip;
    const int n = 240;
    auto plan = [&](const std::vector<RigidTransform>& raw, double factor) {
        return plan_path(raw, 0, [&](PlannerOptions& o) { o.fast_move_factor = factor; });
    };
    const double factor = PlannerOptions{}.fast_move_factor;
    ASSERT_GT(factor, 0);
    {
        const auto [input, with, without] = whip_jitter(whip, n, plan, factor);
        EXPECT_LT(with, 0.5 * input) << with << " " << without << " " << input;
        EXPECT_LT(with, 0.5 * without) << with << " " << without << " " << input;
    }
    expect_same_without_fast_moves(profiles, n, plan, factor, 0.0, 0);
}

// Along a steady pan (3 px/frame from frame 30, under mild shake) the
// one-sided average lags by about 50 px, more than the 25.6 px margin: the
// correction sat at the budget's edge on every frame from 150 on, and the
// clamp passed the shake through (true jitter 0.72 of the input's here).
// With the lag held to causal_lag_margin_share (0.75) of the margin, the
// rest is left to the shake: the correction meets the edge on none of those
// 150 frames (with 0.9, on 26; asserted: under 50), and the true jitter
// falls to 0.51 of the input's (asserted: below 0.85 of the plan without
// the rule).
TEST(CausalGimbal, KeepsAPansLagOffTheBudgetsEdge) {
    synth::ShakeProfile pan = fast_move_profiles().mild;
    pan.pan_px_per_frame = {3.0, 0.0};
    pan.pan_start_frame = 30;
    const int n = 300;
    const auto poses = synth::camera_path(pan, n);
    const auto intended = synth::intended_path(pan, n);
    const auto raw = raw_path(poses);
    const double share = PlannerOptions{}.causal_lag_margin_share;
    ASSERT_GT(share, 0.0);
    ASSERT_LT(share, 1.0);
    auto plan = [&](double lag_share) {
        return plan_path(raw, 0, [&](PlannerOptions& o) { o.causal_lag_margin_share = lag_share; });
    };
    const auto with = plan(share), without = plan(0.0);
    // Frames from 150 on whose correction is at the budget's edge (1% more
    // of it would leave the budget): where the clamp passes the shake.
    const CropBudget budget = CropBudget::for_frame(0.08, kSize);
    auto frames_at_edge = [&](const std::vector<RigidTransform>& out) {
        int at_edge = 0;
        for (int i = 150; i < n; ++i) {
            const RigidTransform c = compose(out[std::size_t(i)], inverse(raw[std::size_t(i)]));
            EXPECT_TRUE(budget.holds(c)) << "frame " << i;
            at_edge += !budget.holds({1.01 * c.dx_px, 1.01 * c.dy_px, 1.01 * c.angle_rad});
        }
        return at_edge;
    };
    const int edge_with = frames_at_edge(with), edge_without = frames_at_edge(without);
    EXPECT_LT(edge_with, 50) << edge_without;
    EXPECT_GT(edge_without, 140) << edge_with;
    const double input = true_jitter(raw, poses, intended);
    const double j_with = true_jitter(with, poses, intended);
    const double j_without = true_jitter(without, poses, intended);
    EXPECT_LT(j_with, 0.85 * j_without) << j_with << " " << j_without << " " << input;
}

// A whip pan that builds up over two frames (6 then 20 px against a typical
// 3.4: bench/smoother-tradeoff's whip-pan at 8 of seeds 1-12) misses the
// fast-move test on both, and its 20-26 px a frame straddle the test; the
// gimbal then absorbed the first frames into its correction, clamped at the
// budget's edge, and held that correction through the move: the view stayed
// a whole margin behind the intended one for the 30 frames of its fade, and
// the true jitter was 0.33-1.7 of the input's (mean 3.10 px on these twelve
// seeds, 5.5 and 5.8 px at seeds 3 and 4). With the move's ramps counted
// (after a fast motion, and where two motions in the same direction together
// pass the test) it is 1.05-1.44 px, 0.31-0.43 of the input's, but for seed 4
// (2.86 px, 0.85: its whip's first two motions, 3.5 and 17.5 px, miss the
// two-frame test by half a pixel); mild and strong shake plan bit for bit as
// without.
TEST(CausalGimbal, FollowsTheRampsOfAFastMove) {
    const FastMoveProfiles profiles = fast_move_profiles();
    const int n = 240;
    ASSERT_TRUE(PlannerOptions{}.causal_fast_move_ramps);
    auto plan = [&](const std::vector<RigidTransform>& raw, double on) {
        return plan_path(raw, 0, [&](PlannerOptions& o) { o.causal_fast_move_ramps = on != 0; });
    };
    double with = 0, without = 0;
    for (unsigned seed = 1; seed <= 12; ++seed) {
        synth::ShakeProfile whip = profiles.whip;
        whip.seed = seed;
        const auto j = whip_jitter(whip, n, plan, 1.0);
        EXPECT_LT(j.with, 0.9 * j.input) << "seed " << seed;
        EXPECT_LT(j.with, j.without + 0.05) << "seed " << seed;
        with += j.with / 12;
        without += j.without / 12;
    }
    EXPECT_LT(with, 0.6 * without) << with << " " << without;
    expect_same_without_fast_moves(profiles, n, plan, 1.0, 0.0, 0);
}

// The window plan (15 and 30 frames of look-ahead, and the two-pass plan
// over a recording) pins its path to the raw one on the frames of a fast
// move (src/plan/fast_move.hpp): rounding a whip pan's start and end, it
// left the view up to 15 px off the intended one for several frames (on
// bench/smoother-tradeoff's whip-pan the output was shakier than the input
// at 30 frames and two-pass). Here it is 0.48 / 0.52 / 0.30 of the input's
// true jitter at 15 / 30 frames / two-pass and 0.72 / 0.59 / 0.34 of the
// unpinned plan's (asserted: below 0.6 and 0.8),
// and the mild and strong shake without a whip never trigger it (bit for
// bit the same plan).
TEST(WindowPlan, FollowsAFastMoveAndNothingElse) {
    const FastMoveProfiles profiles = fast_move_profiles();
    const synth::ShakeProfile& whip = profiles.whip;
    const int n = 240;
    const double scale = PlannerOptions{}.fast_move_follow_scale;
    ASSERT_GT(scale, 1.0);
    for (const int lookahead : {15, 30, -1}) {
        auto plan = [&](const std::vector<RigidTransform>& raw, double follow_scale) {
            return plan_path(raw, lookahead,
                             [&](PlannerOptions& o) { o.fast_move_follow_scale = follow_scale; });
        };
        const auto [input, with, without] = whip_jitter(whip, n, plan, scale);
        EXPECT_LT(with, 0.6 * input) << lookahead << ": " << with << " " << without << " " << input;
        EXPECT_LT(with, 0.8 * without)
            << lookahead << ": " << with << " " << without << " " << input;
        expect_same_without_fast_moves(profiles, n, plan, scale, 0.0, lookahead);
    }
}

// A whip pan's first and last frames, where it speeds up and slows down,
// can miss the fast-move factor by a fraction of a pixel: the plan then
// rounds the move's start or end by a frame and leaves the view off the
// intended one around it. Its ramps (the motions next to a fast move that
// pass the test at fast_move_ramp_share of the factor) are pinned as well:
// over whip paths of eight seeds the true jitter falls at every
// look-ahead, and the same shake without a whip, or strong shake, plans
// bit for bit as without the ramp rule.
TEST(WindowPlan, PinsTheRampsOfAFastMove) {
    const FastMoveProfiles profiles = fast_move_profiles();
    const int n = 240;
    const double share = PlannerOptions{}.fast_move_ramp_share;
    ASSERT_LT(share, 1.0);
    for (const int lookahead : {15, 30, -1}) {
        // ramp share 1: the ramp test is the fast-move test itself
        auto plan = [&](const std::vector<RigidTransform>& raw, double ramp_share) {
            return plan_path(raw, lookahead, [&](PlannerOptions& o) {
                o.fast_move_ramp_share = ramp_share > 0 ? ramp_share : 1.0;
            });
        };
        double with = 0, without = 0;
        for (unsigned seed = 1; seed <= 8; ++seed) {
            synth::ShakeProfile whip = profiles.whip;
            whip.seed = seed;
            const auto j = whip_jitter(whip, n, plan, share);
            EXPECT_LT(j.with, j.without + 0.05) << lookahead << " seed " << seed;
            with += j.with / 8;
            without += j.without / 8;
        }
        EXPECT_LT(with, 0.9 * without) << lookahead << ": " << with << " " << without;
        expect_same_without_fast_moves(profiles, n, plan, share, 1.0, lookahead);
    }
}

// A jump in the raw path over one frame (here a wrong estimate: the path
// steps by 40 px and 2 degrees while the camera did not move, as on
// drone_chase_indoor's frame 9) is not planned through: the correction is
// carried across it unchanged, so the output moves with the input there
// (the correction changes by under 1 px at the jump). Without the jump
// rule the plan pulled towards both sides of the step and swung the
// correction across the budget, jumping by over 10 px at the step.
TEST(WindowPlan, CarriesItsCorrectionAcrossAJump) {
    const FastMoveProfiles profiles = fast_move_profiles();
    const int n = 150, at = 60;
    auto raw = raw_path(synth::camera_path(profiles.mild, n));
    for (int k = at; k < n; ++k) {
        raw[std::size_t(k)].dx_px -= 40.0;
        raw[std::size_t(k)].angle_rad += 2.0 * M_PI / 180.0;
    }
    for (const int lookahead : {15, 30, -1}) {
        auto plan = [&](int jump_frames) {
            return plan_path(raw, lookahead,
                             [&](PlannerOptions& o) { o.fast_move_jump_frames = jump_frames; });
        };
        // The change of the correction at the jump, px at the corners.
        auto step = [&](const std::vector<RigidTransform>& out) {
            const auto k = std::size_t(at);
            const RigidTransform a = compose(out[k - 1], inverse(raw[k - 1]));
            const RigidTransform b = compose(out[k], inverse(raw[k]));
            return corner_motion_px(a, b, 0.5 * std::hypot(kSize.width, kSize.height));
        };
        const auto with = plan(PlannerOptions{}.fast_move_jump_frames), without = plan(0);
        ASSERT_EQ(with.size(), raw.size());
        const CropBudget budget = CropBudget::for_frame(0.08, kSize);
        for (std::size_t i = 0; i < raw.size(); ++i)
            EXPECT_TRUE(budget.holds(compose(with[i], inverse(raw[i])))) << "frame " << i;
        EXPECT_LT(step(with), 1.0) << lookahead;
        EXPECT_GT(step(without), 10.0) << lookahead;
    }
}

// The plan re-plans past_frames committed frames with the new ones. At 30
// (the window 46 frames at 15 of look-ahead, shorter than the acceleration
// term's cut-off of 60-90 frames) the frame to commit sat close to the
// plan's free start, and the plan's start wandered from one frame's plan to
// the next; with 60 the true jitter falls over eight seeds of the handheld
// shake and of a whip pan, at every look-ahead, and on no seed is it more
// than a hair higher (bench/smoother-tradeoff, mean of seeds 1-8 at 15
// frames: whip-pan 1.43 -> 0.98 px, handheld-walk 0.60 -> 0.55).
TEST(WindowPlan, ReplansSixtyPastFrames) {
    ASSERT_EQ(PlannerOptions{}.past_frames, 60);
    const int n = 240;
    for (const int lookahead : {15, 30, -1}) {
        for (const bool whip : {false, true}) {
            double longer = 0, shorter = 0;
            for (unsigned seed = 1; seed <= 8; ++seed) {
                synth::ShakeProfile p = whip ? fast_move_profiles().whip : handheld();
                p.seed = seed;
                const auto poses = synth::camera_path(p, n);
                const auto intended = synth::intended_path(p, n);
                const auto raw = raw_path(poses);
                const double with =
                    true_jitter(plan_path(raw, lookahead, [](PlannerOptions&) {}), poses, intended);
                const double without = true_jitter(
                    plan_path(raw, lookahead, [](PlannerOptions& o) { o.past_frames = 30; }), poses,
                    intended);
                EXPECT_LT(with, without + 0.05)
                    << lookahead << " whip " << whip << " seed " << seed;
                longer += with / 8;
                shorter += without / 8;
            }
            EXPECT_LT(longer, 0.97 * shorter)
                << lookahead << " whip " << whip << ": " << longer << " vs " << shorter;
        }
    }
}

// Real handheld shake has much of its energy at periods of 10-30 frames
// (docs/smoothing.md, "On real footage"): here a jitter low-passed over 8
// frames. The acceleration weight at 15 frames of look-ahead, 2e4 with the
// Huber threshold 0.0083 px/frame^2 (turning into a pan costs 1.2x what it
// did at 1e4 and 0.014), leaves less of it than those weights did, over
// eight seeds, at 15 and 30 frames of look-ahead and two-pass.
TEST(ConstrainedPlanner, HeavierWeightsRemoveSlowShake) {
    const int n = 240;
    for (const int lookahead : {15, 30, -1}) {
        double heavier = 0, lighter = 0;
        for (unsigned seed = 1; seed <= 8; ++seed) {
            synth::ShakeProfile p;
            p.jitter_px = 6.0;
            p.jitter_deg = 0.3;
            p.correlation_frames = 8.0;
            p.seed = seed;
            const auto poses = synth::camera_path(p, n);
            const auto intended = synth::intended_path(p, n);
            const auto raw = raw_path(poses);
            heavier +=
                true_jitter(plan_path(raw, lookahead, [](PlannerOptions&) {}), poses, intended) / 8;
            lighter += true_jitter(plan_path(raw, lookahead,
                                             [](PlannerOptions& o) {
                                                 o.acceleration_weight = 1e4;
                                                 o.acceleration_huber_px = 0.014;
                                             }),
                                   poses, intended) /
                       8;
        }
        EXPECT_LT(heavier, 0.95 * lighter) << lookahead << ": " << heavier << " vs " << lighter;
    }
}

// Below 10 frames of look-ahead smoother=planner is the gimbal with its
// averages seeing the look-ahead: it holds exactly L frames back, gives
// every frame out at the end of the stream, keeps every correction inside
// the budget, and is steadier than the causal gimbal on handheld shake.
TEST(CausalGimbal, LookaheadHoldsItsFramesAndIsSteadier) {
    const synth::ShakeProfile p = handheld();
    const auto poses = synth::camera_path(p, 300);
    const auto intended = synth::intended_path(p, 300);
    const auto raw = raw_path(poses);
    const CropBudget budget = CropBudget::for_frame(0.08, kSize);
    auto causal = make_smoother(planner_config(0, 0.08));
    const double causal_jitter = true_jitter(run(*causal, raw), poses, intended);
    for (int l : {3, 5, 9}) {
        auto s = make_smoother(planner_config(l, 0.08));
        EXPECT_EQ(s->lookahead_frames(), l);
        int held = 0;
        const auto out = run(*s, raw, &held);
        EXPECT_EQ(held, l);
        ASSERT_EQ(out.size(), raw.size());
        for (std::size_t i = 0; i < out.size(); ++i)
            EXPECT_TRUE(budget.holds(compose(out[i], inverse(raw[i])))) << "frame " << i;
        EXPECT_LT(true_jitter(out, poses, intended), 0.9 * causal_jitter) << "L " << l;
    }
}

TEST(ConstrainedPlanner, ResetForgetsThePath) {
    auto s = make_smoother(planner_config(5, 0.08));
    run(*s, std::vector<RigidTransform>(20, RigidTransform{50, 0, 0}));
    s->reset();
    const auto out = run(*s, std::vector<RigidTransform>(20));
    for (const auto& r : out) EXPECT_NEAR(r.dx_px, 0.0, 1e-9);
}

TEST(BudgetClamp, KalmanAndMovingAverageStayInsideTheBudget) {
    synth::ShakeProfile p;
    p.jitter_px = 10.0;
    p.jitter_deg = 1.5;
    p.pan_px_per_frame = {3.0, 0.0};
    p.pan_start_frame = 50;
    const auto raw = raw_path(synth::camera_path(p, 200));
    const CropBudget budget = CropBudget::for_frame(0.05, kSize);
    for (SmootherKind kind : {SmootherKind::Kalman, SmootherKind::MovingAverage}) {
        for (int l : {0, 10}) {
            StabilizerConfig c;
            c.smoother = kind;
            c.lookahead_frames = l;
            c.border.crop_budget = 0.05;
            auto s = make_smoother(c);
            const auto out = run(*s, raw);
            ASSERT_EQ(out.size(), raw.size());
            for (std::size_t i = 0; i < raw.size(); ++i)
                EXPECT_TRUE(budget.holds(compose(out[i], inverse(raw[i]))))
                    << int(kind) << " L " << l << " " << i;
        }
    }
}
