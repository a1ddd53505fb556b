// The planners (src/plan): tripod's HeldPlan holds the path it was given
// first until the reference changes or it is reset; SmoothedPlan passes the
// rigid path through its smoother and smooths the zoom in its explicit form
// (ZoomSmoother: log zoom as a displacement at the frame corner), the raw
// zoom when it has no zoom smoother.

#include <gtest/gtest.h>

#include <cmath>

#include "plan/held_plan.hpp"
#include "plan/smoothed_plan.hpp"
#include "plan/zoom_smoother.hpp"
#include "smoothing/moving_average_smoother.hpp"
#include "smoothing/passthrough_smoother.hpp"

namespace disstab {
namespace {

const cv::Size kSize(640, 480);

TEST(HeldPlan, HoldsTheFirstPathUntilTheReferenceChanges) {
    HeldPlan p;
    EXPECT_EQ(p.lookahead_frames(), 0);
    const ZoomedTransform a{{1, 2, 0.01}, 1.02}, b{{5, 6, 0.02}, 0.99}, c{{-3, 1, 0}, 1.0};
    p.push(a, kSize);
    ASSERT_TRUE(p.pop());
    p.push(b, kSize);
    const auto held = p.pop();
    ASSERT_TRUE(held);
    EXPECT_EQ(held->rigid.dx_px, 1.0);
    EXPECT_EQ(held->zoom, 1.02);  // the zoom too, exactly
    p.reference_changed();
    p.push(c, kSize);
    p.push(a, kSize);
    EXPECT_EQ(p.pop()->rigid.dx_px, -3.0);
    EXPECT_EQ(p.pop()->rigid.dx_px, -3.0);
    EXPECT_FALSE(p.pop());
    p.reset();
    p.push(b, kSize);
    EXPECT_EQ(p.pop()->rigid.dx_px, 5.0);
}

TEST(SmoothedPlan, WithoutAZoomSmootherThePlannedZoomIsTheRawOne) {
    SmoothedPlan p(std::make_unique<PassthroughSmoother>(), nullptr);
    p.push({{1, 2, 0}, 1.25}, kSize);
    const auto plan = p.pop();
    ASSERT_TRUE(plan);
    EXPECT_EQ(plan->rigid.dx_px, 1.0);
    EXPECT_EQ(plan->zoom, 1.25);
}

TEST(SmoothedPlan, ZoomIsSmoothedInLogAtTheFrameCorner) {
    SmoothedPlan p(std::make_unique<MovingAverageSmoother>(1),
                   std::make_unique<ZoomSmoother>(std::make_unique<MovingAverageSmoother>(1)));
    EXPECT_EQ(p.lookahead_frames(), 1);
    const double zooms[] = {1.0, 1.1, 1.0 / 1.1};
    for (double z : zooms) p.push({{}, z}, kSize);
    p.drain();
    ASSERT_TRUE(p.pop());
    const auto middle = p.pop();
    ASSERT_TRUE(middle);
    // the boxcar of log zoom over the three frames: log(1) + log(1.1) - log(1.1) = 0
    EXPECT_NEAR(middle->zoom, 1.0, 1e-12);
    EXPECT_EQ(ZoomSmoother::lever_px(kSize), 400.0);
}

TEST(SmoothedPlan, ResetForgetsWhatWasPushed) {
    SmoothedPlan p(std::make_unique<MovingAverageSmoother>(2), nullptr);
    p.push({}, kSize);
    p.push({}, kSize);
    p.reset();
    p.drain();
    EXPECT_FALSE(p.pop());
}

}  // namespace
}  // namespace disstab
