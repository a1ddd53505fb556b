#include <gtest/gtest.h>

#include <cmath>

#include "disstab/stabilizer.hpp"
#include "path_metrics.hpp"
#include "smoothing/moving_average_smoother.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;

TEST(MovingAverageSmoother, HoldsLookaheadFramesThenOneOutPerIn) {
    for (int lookahead : {1, 3, 7}) {
        MovingAverageSmoother s(lookahead);
        EXPECT_EQ(s.lookahead_frames(), lookahead);
        int popped = 0;
        for (int i = 0; i < 20; ++i) {
            s.push({double(i), 0, 0});
            while (s.pop_smoothed()) ++popped;
            EXPECT_EQ(popped, std::max(0, i + 1 - lookahead)) << "lookahead " << lookahead;
        }
        s.drain();
        while (s.pop_smoothed()) ++popped;
        EXPECT_EQ(popped, 20);  // every push pops after drain
    }
}

TEST(MovingAverageSmoother, BoxcarOfThreeIsTheDeckFilter) {
    MovingAverageSmoother s(1);
    const double x[] = {0, 3, -3, 6, 0};
    for (double v : x) s.push({v, 0, 0});
    s.drain();
    std::vector<double> out;
    while (auto p = s.pop_smoothed()) out.push_back(p->dx_px);
    ASSERT_EQ(out.size(), 5u);
    EXPECT_DOUBLE_EQ(out[0], 0);  // window shrinks to the frame itself
    EXPECT_DOUBLE_EQ(out[1], 0);  // (0 + 3 - 3) / 3
    EXPECT_DOUBLE_EQ(out[2], 2);  // (3 - 3 + 6) / 3
    EXPECT_DOUBLE_EQ(out[3], 1);  // (-3 + 6 + 0) / 3
    EXPECT_DOUBLE_EQ(out[4], 0);
}

TEST(MovingAverageSmoother, ConstantPanPassesExactly) {
    MovingAverageSmoother s(5);
    std::vector<RigidTransform> out;
    for (int i = 0; i < 40; ++i) {
        s.push({2.0 * i, -0.5 * i, 0.001 * i});
        while (auto p = s.pop_smoothed()) out.push_back(*p);
    }
    s.drain();
    while (auto p = s.pop_smoothed()) out.push_back(*p);
    ASSERT_EQ(out.size(), 40u);
    for (int i = 0; i < 40; ++i) {
        EXPECT_NEAR(out[i].dx_px, 2.0 * i, 1e-9);
        EXPECT_NEAR(out[i].dy_px, -0.5 * i, 1e-9);
        EXPECT_NEAR(out[i].angle_rad, 0.001 * i, 1e-12);
    }
}

TEST(MovingAverageSmoother, ReducesJitter) {
    synth::ShakeProfile profile;
    profile.correlation_frames = 0.5;
    profile.pan_px_per_frame = {1.0, 0};
    const auto raw = synth::camera_path(profile, 200);
    MovingAverageSmoother s(7);
    std::vector<double> in, out;
    for (const auto& p : raw) {
        s.push(p);
        in.push_back(p.dx_px);
        while (auto q = s.pop_smoothed()) out.push_back(q->dx_px);
    }
    s.drain();
    while (auto q = s.pop_smoothed()) out.push_back(q->dx_px);
    ASSERT_EQ(out.size(), in.size());
    EXPECT_LT(test::high_pass_rms(out, 5), test::high_pass_rms(in, 5) / 3.0);
}

TEST(MovingAverageSmoother, RejectsZeroLookahead) {
    EXPECT_THROW(MovingAverageSmoother{0}, std::invalid_argument);
}

TEST(StabilizerWithLookahead, ReportsLatencyAndDrainsEveryFrame) {
    StabilizerConfig config;
    config.smoother = SmootherKind::MovingAverage;
    config.lookahead_frames = 4;
    Stabilizer stab(config);
    EXPECT_EQ(stab.latency_frames(), 4);
    synth::SyntheticScene scene({320, 240}, 6);
    std::vector<std::uint64_t> order;
    for (int i = 0; i < 12; ++i) {
        stab.push(scene.render({1.5 * i, 0, 0}, i), LumaSource::Grey);
        while (auto r = stab.pop()) order.push_back(r->index);
        EXPECT_EQ(order.size(), std::size_t(std::max(0, i + 1 - 4)));
    }
    stab.drain();
    while (auto r = stab.pop()) order.push_back(r->index);
    ASSERT_EQ(order.size(), 12u);
    for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i);
}

TEST(StabilizerWithLookahead, DiscontinuityFinishesHeldFramesAndRestarts) {
    StabilizerConfig config;
    config.smoother = SmootherKind::MovingAverage;
    config.lookahead_frames = 3;
    Stabilizer stab(config);
    synth::SyntheticScene scene({320, 240}, 6);
    int out = 0;
    for (int i = 0; i < 5; ++i) {
        stab.push(scene.render({2.0 * i, 0, 0}, i), LumaSource::Grey);
        while (stab.pop()) ++out;
    }
    EXPECT_EQ(out, 2);
    stab.discontinuity();
    while (stab.pop()) ++out;
    EXPECT_EQ(out, 5);  // nothing dropped
    stab.push(scene.render({50, 0, 0}, 9), LumaSource::Grey);
    stab.drain();
    auto r = stab.pop();
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->analysed);
    EXPECT_TRUE(r->raw_path.is_identity());
    EXPECT_TRUE(r->correction.is_identity());
}
