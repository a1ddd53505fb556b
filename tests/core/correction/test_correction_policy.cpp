// The correction policy (src/correction): the limits clamp each component
// and say so, negative is unlimited; the correction is exactly the identity
// when the plan is the raw path; planned o raw^-1 otherwise; a replayed
// correction keeps the file's zoom unless the border zooms itself.

#include <gtest/gtest.h>

#include <cmath>

#include "disstab/correction_policy.hpp"
#include "warp/correction_limits.hpp"

namespace disstab {
namespace {

TEST(CorrectionLimits, NegativeIsUnlimited) {
    RigidTransform c{123.0, -45.0, 0.3};
    EXPECT_FALSE(limit_correction(c, CorrectionLimits{}));
    EXPECT_EQ(c.dx_px, 123.0);
    EXPECT_EQ(c.dy_px, -45.0);
    EXPECT_EQ(c.angle_rad, 0.3);
}

TEST(CorrectionLimits, EachComponentIsClampedSymmetrically) {
    const CorrectionLimits l{5.0, 2.0, 1.0};
    RigidTransform c{7.0, -3.0, rad_from_deg(-2.0)};
    EXPECT_TRUE(limit_correction(c, l));
    EXPECT_EQ(c.dx_px, 5.0);
    EXPECT_EQ(c.dy_px, -2.0);
    EXPECT_DOUBLE_EQ(c.angle_rad, rad_from_deg(-1.0));
    // every component is clamped, not only the first one found
    RigidTransform only_angle{1.0, 1.0, rad_from_deg(3.0)};
    EXPECT_TRUE(limit_correction(only_angle, l));
    EXPECT_EQ(only_angle.dx_px, 1.0);
    EXPECT_DOUBLE_EQ(only_angle.angle_rad, rad_from_deg(1.0));
}

TEST(CorrectionLimits, WithinTheLimitsIsUntouched) {
    const CorrectionLimits l{5.0, 5.0, 1.0};
    RigidTransform c{5.0, -5.0, rad_from_deg(0.5)};
    EXPECT_FALSE(limit_correction(c, l));
    EXPECT_EQ(c.dx_px, 5.0);
    EXPECT_EQ(c.dy_px, -5.0);
}

FrameResult planned(const RigidTransform& raw, const RigidTransform& plan) {
    FrameResult r;
    r.size = {640, 480};
    r.raw_path = raw;
    r.smoothed_path = plan;
    return r;
}

TEST(CorrectionPolicy, ThePlanEqualToTheRawPathIsExactlyTheIdentity) {
    CorrectionPolicy policy{StabilizerConfig{}};
    FrameResult r = planned({3.1, -2.7, 0.01}, {3.1, -2.7, 0.01});
    policy.decide(r);
    EXPECT_TRUE(r.applied().is_identity());
    EXPECT_FALSE(r.limited);
}

TEST(CorrectionPolicy, CorrectionTakesTheRawPathToThePlan) {
    CorrectionPolicy policy{StabilizerConfig{}};
    FrameResult r = planned({3.0, -2.0, 0.02}, {1.0, 0.5, -0.01});
    policy.decide(r);
    const RigidTransform back = compose(r.correction, r.raw_path);
    EXPECT_NEAR(back.dx_px, 1.0, 1e-12);
    EXPECT_NEAR(back.dy_px, 0.5, 1e-12);
    EXPECT_NEAR(back.angle_rad, -0.01, 1e-12);
    EXPECT_EQ(r.zoom, 1.0);
}

TEST(CorrectionPolicy, LimitsApplyToThePlannedCorrection) {
    StabilizerConfig c;
    c.limits.max_shift_x_px = 1.0;
    CorrectionPolicy policy{c};
    FrameResult r = planned({10.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
    policy.decide(r);
    EXPECT_TRUE(r.limited);
    EXPECT_EQ(r.correction.dx_px, -1.0);
}

TEST(CorrectionPolicy, CropZoomsOnTopOfTheCorrection) {
    StabilizerConfig c;
    c.border.kind = BorderKind::Crop;
    c.border.zoom_percent = 10.0;
    CorrectionPolicy policy{c};
    FrameResult r = planned({10.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
    policy.decide(r);
    EXPECT_DOUBLE_EQ(r.zoom, 1.1);
}

TEST(CorrectionPolicy, ReplayKeepsTheFilesZoomUnlessTheBorderZooms) {
    FrameResult r = planned({}, {});
    r.correction = {2.0, 0.0, 0.0};
    CorrectionPolicy black{StabilizerConfig{}};
    black.replay(r, 1.07);
    EXPECT_EQ(r.zoom, 1.07);
    StabilizerConfig c;
    c.border.kind = BorderKind::Crop;
    c.border.zoom_percent = 5.0;
    CorrectionPolicy crop{c};
    crop.replay(r, 1.07);
    EXPECT_DOUBLE_EQ(r.zoom, 1.05);
}

}  // namespace
}  // namespace disstab
