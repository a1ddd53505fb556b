// The Stabilizer's queue, path and reconfiguration logic with a scripted
// motion source (scripted_source.hpp): what comes out, in which order, when,
// and what a discontinuity, a reset and a rebuild do to frames in flight.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "disstab/stabilizer.hpp"
#include "scripted_source.hpp"

namespace disstab {
namespace {

using testing::frame;
using testing::scripted_config;
using testing::scripted_stages;
using testing::wander;

bool near(const RigidTransform& a, const RigidTransform& b, double tol) {
    return std::abs(a.dx_px - b.dx_px) <= tol && std::abs(a.dy_px - b.dy_px) <= tol &&
           std::abs(a.angle_rad - b.angle_rad) <= tol;
}

std::vector<FrameResult> pop_all(Stabilizer& s) {
    std::vector<FrameResult> out;
    while (auto r = s.pop()) out.push_back(*r);
    return out;
}

StabilizerConfig moving_average(int lookahead) {
    StabilizerConfig c = scripted_config();
    c.smoother = SmootherKind::MovingAverage;
    c.lookahead_frames = lookahead;
    return c;
}

TEST(StabilizerQueue, RawPathIsTheScriptedPathAndResultsComeInOrderAfterTheLookahead) {
    const auto path = wander(12);
    Stabilizer s(moving_average(3), {}, scripted_stages(path));
    EXPECT_EQ(s.latency_frames(), 3);
    std::vector<FrameResult> out;
    for (int i = 0; i < 12; ++i) {
        s.push(frame(i), LumaSource::Grey);
        std::vector<FrameResult> now = pop_all(s);
        // a frame comes out once the 3 after it are in
        EXPECT_EQ(int(now.size()), i >= 3 ? 1 : 0) << "after frame " << i;
        out.insert(out.end(), now.begin(), now.end());
    }
    s.drain();
    for (const FrameResult& r : pop_all(s)) out.push_back(r);
    ASSERT_EQ(out.size(), 12u);
    for (int i = 0; i < 12; ++i) {
        EXPECT_EQ(out[std::size_t(i)].index, std::uint64_t(i));
        EXPECT_EQ(out[std::size_t(i)].analysed, i > 0);
        EXPECT_TRUE(near(out[std::size_t(i)].raw_path, path[std::size_t(i)], 1e-9)) << i;
        // correction o raw = plan
        EXPECT_TRUE(near(compose(out[std::size_t(i)].correction, out[std::size_t(i)].raw_path),
                         out[std::size_t(i)].smoothed_path, 1e-9));
    }
}

TEST(StabilizerQueue, SmootherNoneIsExactlyTheIdentity) {
    StabilizerConfig c = scripted_config();
    c.smoother = SmootherKind::None;
    Stabilizer s(c, {}, scripted_stages(wander(6)));
    for (int i = 0; i < 6; ++i) {
        s.push(frame(i), LumaSource::Grey);
        const auto r = s.pop();
        ASSERT_TRUE(r);
        EXPECT_TRUE(r->applied().is_identity()) << i;
    }
}

TEST(StabilizerQueue, DiscontinuityFinishesFramesInFlightAndRestartsThePath) {
    const auto path = wander(10);
    Stabilizer s(moving_average(4), {}, scripted_stages(path));
    for (int i = 0; i < 5; ++i) s.push(frame(i), LumaSource::Grey);
    EXPECT_EQ(pop_all(s).size(), 1u);
    s.discontinuity();
    const auto finished = pop_all(s);
    ASSERT_EQ(finished.size(), 4u);  // frames 1..4, none dropped
    EXPECT_EQ(finished.front().index, 1u);
    s.push(frame(5), LumaSource::Grey);
    s.push(frame(6), LumaSource::Grey);
    s.drain();
    const auto after = pop_all(s);
    ASSERT_EQ(after.size(), 2u);
    EXPECT_FALSE(after[0].analysed);                            // a new path ...
    EXPECT_TRUE(near(after[0].raw_path, RigidTransform{}, 0));  // ... from the identity
    EXPECT_TRUE(near(after[1].raw_path, compose(path[6], inverse(path[5])), 1e-9));
}

TEST(StabilizerQueue, ResetDropsEverything) {
    Stabilizer s(moving_average(4), {}, scripted_stages(wander(8)));
    for (int i = 0; i < 3; ++i) s.push(frame(i), LumaSource::Grey);
    s.reset();
    s.drain();
    EXPECT_FALSE(s.pop());
}

// Issue 13: a rebuild used to drop the frames the core held (the element
// drained the core itself first). Now they come out as a discontinuity
// would have finished them, and the next frame starts a new path.
TEST(StabilizerQueue, RebuildKeepsFramesInFlight) {
    const auto path = wander(12);
    Stabilizer rebuilt(moving_average(5), {}, scripted_stages(path));
    Stabilizer cut(moving_average(5), {}, scripted_stages(path));
    for (int i = 0; i < 4; ++i) {
        rebuilt.push(frame(i), LumaSource::Grey);
        cut.push(frame(i), LumaSource::Grey);
    }
    StabilizerConfig other = moving_average(2);  // look-ahead: a rebuild
    ASSERT_TRUE(needs_rebuild(rebuilt.config(), other));
    rebuilt.configure(other);
    cut.discontinuity();
    const auto a = pop_all(rebuilt), b = pop_all(cut);
    ASSERT_EQ(a.size(), 4u);
    ASSERT_EQ(b.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(a[i].index, i);
        EXPECT_TRUE(near(a[i].smoothed_path, b[i].smoothed_path, 0)) << i;
        EXPECT_TRUE(near(a[i].correction, b[i].correction, 0)) << i;
    }
    EXPECT_EQ(rebuilt.latency_frames(), 2);
    rebuilt.push(frame(4), LumaSource::Grey);
    rebuilt.drain();
    const auto next = pop_all(rebuilt);
    ASSERT_EQ(next.size(), 1u);
    EXPECT_EQ(next[0].index, 4u);
    EXPECT_FALSE(next[0].analysed);
}

TEST(StabilizerQueue, RetuneKeepsThePath) {
    const auto path = wander(8);
    Stabilizer s(scripted_config(), {}, scripted_stages(path));
    s.push(frame(0), LumaSource::Grey);
    s.push(frame(1), LumaSource::Grey);
    pop_all(s);
    StabilizerConfig tuned = s.config();
    tuned.kalman.measurement_noise = 9.0;
    tuned.limits.max_shift_x_px = 0.5;
    ASSERT_FALSE(needs_rebuild(s.config(), tuned));
    s.configure(tuned);
    s.push(frame(2), LumaSource::Grey);
    const auto r = s.pop();
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->analysed);
    EXPECT_TRUE(near(r->raw_path, path[2], 1e-9));
    EXPECT_LE(std::abs(r->correction.dx_px), 0.5);
}

// Tripod is a planner that holds: the plan is the raw path of the reference
// frame, decided at once (no latency), so the correction undoes all motion
// since the reference; a reference out of reach is given up for the
// current frame, whose path is then held.
TEST(StabilizerTripod, HoldsTheReferenceUntilItIsLost) {
    std::vector<RigidTransform> path = wander(10);
    for (int i = 6; i < 10; ++i) path[std::size_t(i)].dx_px += 20.0;  // beyond 0.2 * 64 px of reach
    StabilizerConfig c = scripted_config();
    c.tripod = true;
    c.lookahead_frames = 5;  // ignored: tripod decides at once
    Stabilizer s(c, {}, scripted_stages(path));
    EXPECT_EQ(s.latency_frames(), 0);
    std::vector<FrameResult> out;
    for (int i = 0; i < 10; ++i) {
        s.push(frame(i), LumaSource::Grey);
        const auto r = s.pop();
        ASSERT_TRUE(r) << i;
        out.push_back(*r);
    }
    EXPECT_TRUE(out[0].reanchored);
    for (int i = 1; i < 6; ++i) {
        EXPECT_FALSE(out[std::size_t(i)].reanchored) << i;
        EXPECT_TRUE(near(out[std::size_t(i)].smoothed_path, RigidTransform{}, 0)) << i;
        EXPECT_TRUE(near(compose(out[std::size_t(i)].correction, out[std::size_t(i)].raw_path),
                         RigidTransform{}, 1e-9));
    }
    EXPECT_TRUE(out[6].reanchored);
    for (int i = 6; i < 10; ++i)
        EXPECT_TRUE(near(out[std::size_t(i)].smoothed_path, out[6].raw_path, 0)) << i;
    EXPECT_TRUE(out[6].correction.is_identity());
}

TEST(StabilizerStages, AFactoryThatLeavesAStageOutIsAConfigurationError) {
    auto broken = [](const StabilizerConfig& c) {
        Stages s = make_stages(c);
        s.planner.reset();
        return s;
    };
    EXPECT_THROW(Stabilizer(scripted_config(), {}, broken), std::invalid_argument);
}

}  // namespace
}  // namespace disstab
