// The crop budget's linear form (src/plan/crop_budget.hpp) against the
// exact covering zoom of the border policy.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

// The clamp's answer against a search of the budget: no correction inside
// it is nearer to the wanted one (corner pixels, the angle's term weighted
// 4x as in crop_budget.cpp). The angle-first clamp it replaced fails this:
// a turn a little short of the wanted one leaves room for a shift.
TEST(CropBudget, ClampFindsTheNearestCorrectionInside) {
    const cv::Size size(640, 480);
    const CropBudget budget = CropBudget::for_frame(0.08, size);
    const double w =
        4.0 * (budget.lever_x_px * budget.lever_x_px + budget.lever_y_px * budget.lever_y_px);
    auto distance = [&](const RigidTransform& a, const RigidTransform& b) {
        const double dx = a.dx_px - b.dx_px, dy = a.dy_px - b.dy_px, da = a.angle_rad - b.angle_rad;
        return dx * dx + dy * dy + w * da * da;
    };
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double amax = budget.max_angle_rad();
    int beaten_angle_first = 0;
    for (int i = 0; i < 300; ++i) {
        const RigidTransform c{u(rng) * 2.0 * budget.margin_x_px, u(rng) * 2.0 * budget.margin_y_px,
                               u(rng) * 1.5 * amax};
        const RigidTransform got = clamp_correction(c, budget);
        ASSERT_TRUE(budget.holds(got));
        const double d = distance(got, c);
        // Every |angle| on a fine grid, with its best translations (the
        // wanted ones clamped to the room the angle leaves), and the signs of c.
        double best = HUGE_VAL;
        for (int k = 0; k <= 2000; ++k) {
            const double a = std::copysign(amax * k / 2000.0, c.angle_rad);
            const double rx = budget.room_x_px(a), ry = budget.room_y_px(a);
            const RigidTransform p{std::clamp(c.dx_px, -rx, rx), std::clamp(c.dy_px, -ry, ry), a};
            best = std::min(best, distance(p, c));
        }
        EXPECT_LE(d, best + 1e-6) << "i " << i;
        // The angle-first clamp: the angle to the budget's limit, then the shifts.
        const double a = std::clamp(c.angle_rad, -amax, amax);
        const RigidTransform first{std::clamp(c.dx_px, -budget.room_x_px(a), budget.room_x_px(a)),
                                   std::clamp(c.dy_px, -budget.room_y_px(a), budget.room_y_px(a)),
                                   a};
        beaten_angle_first += d < distance(first, c) - 1e-3;
    }
    // Outside the budget in most draws, and there mostly nearer than angle-first.
    EXPECT_GT(beaten_angle_first, 100);
}

TEST(CropBudget, NoBudgetOrNoSizeIsUnlimited) {
    EXPECT_FALSE(CropBudget::for_frame(0.0, {640, 480}).limited);
    EXPECT_FALSE(CropBudget::for_frame(0.1, {0, 0}).limited);
    const RigidTransform far{1e4, -1e4, 1.0};
    EXPECT_TRUE(CropBudget::for_frame(0.0, {640, 480}).holds(far));
}
