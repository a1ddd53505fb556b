// The crop budget's linear form (src/plan/crop_budget.hpp) against the
// exact covering zoom of the border policy.
#include <gtest/gtest.h>

#include <random>

#include "plan/crop_budget.hpp"
#include "warp/zoom_policy.hpp"

using namespace disstab;

TEST(CropBudget, EveryCorrectionInsideIsCoveredByTheBudgetsZoom) {
    const cv::Size size(640, 480);
    std::mt19937 rng(1);
    for (double b : {0.03, 0.08, 0.15}) {
        const CropBudget budget = CropBudget::for_frame(b, size);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        for (int i = 0; i < 2000; ++i) {
            const double a = u(rng) * budget.max_angle_rad();
            const RigidTransform c{u(rng) * budget.room_x_px(a), u(rng) * budget.room_y_px(a), a};
            ASSERT_TRUE(budget.holds(c));
            EXPECT_LE(covering_zoom(c, size, 10.0), 1.0 / (1.0 - b) + 1e-9)
                << "b " << b << " c " << c.dx_px << " " << c.dy_px << " " << c.angle_rad;
        }
    }
}

TEST(CropBudget, TheLinearFormIsTightForPureShifts) {
    const cv::Size size(640, 480);
    const CropBudget budget = CropBudget::for_frame(0.1, size);
    EXPECT_NEAR(covering_zoom({budget.margin_x_px, 0, 0}, size, 10.0), 1.0 / 0.9, 1e-9);
    EXPECT_NEAR(covering_zoom({0, budget.margin_y_px, 0}, size, 10.0), 1.0 / 0.9, 1e-9);
}

TEST(CropBudget, ClampMovesAPathIntoTheBudget) {
    const cv::Size size(640, 480);
    const CropBudget budget = CropBudget::for_frame(0.08, size);
    const RigidTransform raw{120.0, -40.0, 0.05};
    for (const RigidTransform& smoothed : {RigidTransform{0, 0, 0}, RigidTransform{200, 10, -0.1},
                                           RigidTransform{121, -41, 0.051}}) {
        const RigidTransform s = within_budget(smoothed, raw, budget);
        EXPECT_TRUE(budget.holds(compose(s, inverse(raw))));
    }
    // Inside already: unchanged, bit for bit.
    const RigidTransform inside{121, -41, 0.051};
    const RigidTransform s = within_budget(inside, raw, budget);
    EXPECT_EQ(s.dx_px, inside.dx_px);
    EXPECT_EQ(s.dy_px, inside.dy_px);
    EXPECT_EQ(s.angle_rad, inside.angle_rad);
}

TEST(CropBudget, NoBudgetOrNoSizeIsUnlimited) {
    EXPECT_FALSE(CropBudget::for_frame(0.0, {640, 480}).limited);
    EXPECT_FALSE(CropBudget::for_frame(0.1, {0, 0}).limited);
    const RigidTransform far{1e4, -1e4, 1.0};
    EXPECT_TRUE(CropBudget::for_frame(0.0, {640, 480}).holds(far));
}
