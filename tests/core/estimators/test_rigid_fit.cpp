// src/estimators/rigid_fit: the least-squares and robust rigid fits every
// correspondence-based estimator ends in, against known motions.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "estimators/rigid_fit.hpp"

using namespace disstab;

namespace {

const cv::Point2d kCentre(159.5, 119.5);

// A grid of points over a 320x240 frame moved exactly by `t` about kCentre,
// plus Gaussian noise of noise_px on each flow component.
Correspondences moved_grid(const RigidTransform& t, double noise_px, std::uint64_t seed) {
    Correspondences c;
    cv::RNG rng(seed);
    for (int y = 10; y < 240; y += 20)
        for (int x = 10; x < 320; x += 20) {
            const cv::Point2d p(x, y);
            c.points.push_back(p);
            c.flows.push_back(apply(t, p, kCentre) - p +
                              cv::Point2d(rng.gaussian(noise_px), rng.gaussian(noise_px)));
        }
    return c;
}

// Replaces every `every`-th flow by one of an unrelated motion (a moving
// object, a mismatch): several pixels off the true one in a random direction.
int add_outliers(Correspondences& c, int every, std::uint64_t seed) {
    cv::RNG rng(seed);
    int replaced = 0;
    for (std::size_t i = 0; i < c.size(); i += every, ++replaced)
        c.flows[i] = cv::Point2d(rng.uniform(-15.0, 15.0), rng.uniform(-15.0, 15.0));
    return replaced;
}

void expect_near(const RigidTransform& got, const RigidTransform& want, double px, double deg) {
    EXPECT_NEAR(got.dx_px, want.dx_px, px);
    EXPECT_NEAR(got.dy_px, want.dy_px, px);
    EXPECT_NEAR(deg_from_rad(got.angle_rad), deg_from_rad(want.angle_rad), deg);
}

}  // namespace

TEST(RigidFit, LeastSquaresIsExactOnExactCorrespondences) {
    for (const RigidTransform& t :
         {RigidTransform{3.0, -2.0, 0.0}, RigidTransform{0.0, 0.0, rad_from_deg(1.5)},
          RigidTransform{-7.25, 4.5, rad_from_deg(-3.0)}}) {
        const Correspondences c = moved_grid(t, 0.0, 1);
        expect_near(fit_rigid_least_squares(c, kCentre), t, 1e-9, 1e-9);
        for (int i = 0; i < int(c.size()); ++i) EXPECT_LT(rigid_residual(c, i, t, kCentre), 1e-9);
    }
}

// Indices and weights choose what the fit sees: a second population given
// zero weight, or left out of the indices, has no say.
TEST(RigidFit, IndicesAndWeightsSelectThePopulation) {
    const RigidTransform camera{2.0, 1.0, rad_from_deg(0.5)}, object{-6.0, 3.0, 0.0};
    const Correspondences a = moved_grid(camera, 0.0, 1), b = moved_grid(object, 0.0, 2);
    Correspondences both = a;
    both.points.insert(both.points.end(), b.points.begin(), b.points.end());
    both.flows.insert(both.flows.end(), b.flows.begin(), b.flows.end());
    std::vector<int> first;
    std::vector<double> weights(both.size(), 0.0);
    for (int i = 0; i < int(a.size()); ++i) {
        first.push_back(i);
        weights[i] = 1.0 + i % 3;  // uneven weights do not bias an exact fit
    }
    expect_near(fit_rigid_least_squares(both, kCentre, {}, first), camera, 1e-9, 1e-9);
    expect_near(fit_rigid_least_squares(both, kCentre, weights), camera, 1e-9, 1e-9);
    // All of them at once: neither motion.
    const RigidTransform mixed = fit_rigid_least_squares(both, kCentre);
    EXPECT_GT(std::abs(mixed.dx_px - camera.dx_px), 1.0);
}

// A quarter of the flows replaced by unrelated ones: plain least squares is
// pulled off by pixels, the Tukey fit from the median start recovers the
// motion to the noise (0.05 px).
TEST(RigidFit, RobustFitRecoversAKnownMotionWithOutliers) {
    for (const RigidTransform& t : {RigidTransform{4.0, -3.0, rad_from_deg(1.0)},
                                    RigidTransform{-9.5, 2.0, rad_from_deg(-2.0)}}) {
        Correspondences c = moved_grid(t, 0.05, 7);
        const int outliers = add_outliers(c, 4, 11);
        ASSERT_GT(outliers, int(c.size()) / 5);
        std::vector<double> fx, fy;
        for (const cv::Point2d& f : c.flows) {
            fx.push_back(f.x);
            fy.push_back(f.y);
        }
        const RigidTransform start{median_of(fx), median_of(fy), 0.0};
        const RigidTransform plain = fit_rigid_least_squares(c, kCentre);
        const RigidTransform robust = fit_rigid_robust(c, kCentre, start, {}, 10);
        expect_near(robust, t, 0.03, 0.01);
        EXPECT_GT(std::hypot(plain.dx_px - t.dx_px, plain.dy_px - t.dy_px), 0.3);
    }
}

// The degenerate inputs every caller can produce: nothing, nothing weighted,
// one point, points all in one place. Finite answers, no rotation invented.
TEST(RigidFit, DegenerateInputs) {
    const Correspondences none;
    EXPECT_TRUE(fit_rigid_least_squares(none, kCentre).is_identity());
    EXPECT_TRUE(fit_rigid_robust(none, kCentre, {}).is_identity());

    const Correspondences c = moved_grid({1.0, 2.0, rad_from_deg(1.0)}, 0.0, 1);
    EXPECT_TRUE(
        fit_rigid_least_squares(c, kCentre, std::vector<double>(c.size(), 0.0)).is_identity());

    // One point, or several at one place: only a translation is observable.
    Correspondences same_place;
    for (int i = 0; i < 5; ++i) {
        same_place.points.emplace_back(100.0, 80.0);
        same_place.flows.emplace_back(2.0 + 0.1 * i, -1.0);
    }
    const RigidTransform t = fit_rigid_least_squares(same_place, same_place.points[0]);
    EXPECT_EQ(t.angle_rad, 0.0);
    EXPECT_NEAR(t.dx_px, 2.2, 1e-12);
    EXPECT_NEAR(t.dy_px, -1.0, 1e-12);
    Correspondences one;
    one.points = {cv::Point2d(10, 10)};
    one.flows = {cv::Point2d(-3, 4)};
    const RigidTransform single = fit_rigid_least_squares(one, one.points[0]);
    EXPECT_EQ(single.angle_rad, 0.0);
    EXPECT_NEAR(single.dx_px, -3.0, 1e-12);
    EXPECT_NEAR(single.dy_px, 4.0, 1e-12);

    // Nothing agrees with the start within the cut-off (the scale capped at
    // 0.25 px, every residual pixels): the start is kept as it is.
    const RigidTransform far{30.0, -30.0, 0.0};
    const RigidTransform kept = fit_rigid_robust(c, kCentre, far, {}, 5, 0.1, 0.25);
    EXPECT_EQ(kept.dx_px, far.dx_px);
    EXPECT_EQ(kept.dy_px, far.dy_px);
    EXPECT_EQ(kept.angle_rad, far.angle_rad);
}

TEST(RigidFit, MedianOf) {
    EXPECT_EQ(median_of({}), 0.0);
    EXPECT_EQ(median_of({3.0}), 3.0);
    EXPECT_EQ(median_of({5.0, -1.0, 2.0}), 2.0);
    EXPECT_EQ(median_of({4.0, 1.0, 3.0, 2.0}), 2.5);
}
