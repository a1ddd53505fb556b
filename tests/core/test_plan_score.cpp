// The true-path measures of bench/smoother-tradeoff (src/metrics/plan_score)
// and its Gaussian reference paths (bench/reference/gaussian_path.hpp),
// against hand-computed cases.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "gaussian_path.hpp"
#include "metrics/plan_score.hpp"
#include "warp/zoom_policy.hpp"

using namespace disstab;
using metrics::Pose;

namespace {

const cv::Size kSize(640, 480);  // half extents (w-1)/2 = 319.5, (h-1)/2 = 239.5

std::vector<metrics::TruthRow> truth_rows(const std::vector<Pose>& poses) {
    std::vector<metrics::TruthRow> rows;
    for (std::size_t t = 0; t < poses.size(); ++t) {
        metrics::TruthRow r;
        r.frame = int(t);
        r.pose = poses[t];
        rows.push_back(r);  // intended: identity
    }
    return rows;
}

}  // namespace

TEST(PlanScore, KeptFractionOfAShiftIsTheUncoveredEdge) {
    // Shifted 10 px right, the left 10 px have no source: 309.5 of 319.5.
    EXPECT_NEAR(metrics::kept_fraction({10, 0, 0}, kSize), 309.5 / 319.5, 1e-12);
    EXPECT_NEAR(metrics::kept_fraction({0, -12, 0}, kSize), 227.5 / 239.5, 1e-12);
    EXPECT_DOUBLE_EQ(metrics::kept_fraction({0, 0, 0}, kSize), 1.0);
    EXPECT_DOUBLE_EQ(metrics::kept_fraction({400, 0, 0}, kSize), 0.0);
}

TEST(PlanScore, KeptFractionOfARotationIsSetByTheCorners) {
    // A rotation by a about the centre: the corner (319.5, 239.5) of the
    // rectangle scaled by s must stay inside after R(-a):
    // s (319.5 cos a + 239.5 sin a) <= 319.5 and s (319.5 sin a + 239.5 cos a) <= 239.5.
    const double a = 0.02;
    const double expected = std::min(319.5 / (319.5 * std::cos(a) + 239.5 * std::sin(a)),
                                     239.5 / (319.5 * std::sin(a) + 239.5 * std::cos(a)));
    EXPECT_NEAR(metrics::kept_fraction({0, 0, a}, kSize), expected, 1e-12);
    EXPECT_NEAR(metrics::kept_fraction({0, 0, -a}, kSize), expected, 1e-12);
}

TEST(PlanScore, KeptFractionIsTheInverseOfTheElementsCoveringZoom) {
    // The metrics library computes it on its own (it links no core code);
    // it must agree with what border=crop zooms by.
    cv::RNG rng(11);
    for (int i = 0; i < 200; ++i) {
        const Pose c{rng.uniform(-40.0, 40.0), rng.uniform(-30.0, 30.0), rng.uniform(-0.05, 0.05)};
        const double zoom = covering_zoom({c.x_px, c.y_px, c.theta_rad}, kSize, 100.0);
        EXPECT_NEAR(metrics::kept_fraction(c, kSize), 1.0 / zoom, 1e-9) << i;
    }
}

TEST(PlanScore, AlternatingShakeLeftInPlaceHasItsHandComputedJitterAndAcceleration) {
    // x_t = A (-1)^t, no correction. The +-15 moving average of (-1)^(t+j)
    // is -(-1)^t / 31 (16 odd j, 15 even), so the high-pass is
    // (-1)^t A 32/31 at every corner; the second difference is 4 A.
    const double A = 2.0;
    const int n = 80;
    std::vector<Pose> poses, none(n);
    for (int t = 0; t < n; ++t) poses.push_back({t % 2 ? -A : A, 0, 0});
    const auto sc = metrics::score_plan(truth_rows(poses), none, kSize);
    ASSERT_TRUE(sc);
    EXPECT_NEAR(sc->true_jitter_px, A * 32.0 / 31.0, 1e-9);
    EXPECT_NEAR(sc->input_accel_rms_px, 4 * A, 1e-9);
    EXPECT_NEAR(sc->accel_rms_px, 4 * A, 1e-9);
    EXPECT_NEAR(sc->accel_peak_px, 4 * A, 1e-9);
    EXPECT_DOUBLE_EQ(sc->crop, 1.0);

    // The correction that undoes the shake: nothing left, and the crop is
    // that of a 2 px shift.
    std::vector<Pose> undo;
    for (const auto& p : poses) undo.push_back({-p.x_px, 0, 0});
    const auto fixed = metrics::score_plan(truth_rows(poses), undo, kSize);
    ASSERT_TRUE(fixed);
    EXPECT_NEAR(fixed->true_jitter_px, 0.0, 1e-9);
    EXPECT_NEAR(fixed->follow_error_px, 0.0, 1e-9);
    EXPECT_NEAR(fixed->accel_rms_px, 0.0, 1e-9);
    EXPECT_NEAR(fixed->crop, 317.5 / 319.5, 1e-12);
}

TEST(PlanScore, ConstantLagBehindAPanIsAFollowErrorNotJitter) {
    // Intended pan 3 px/frame; the output shows it 6 px late on every frame:
    // a constant offset, removed by the follow error's mean, no jitter.
    const int n = 60;
    std::vector<metrics::TruthRow> rows;
    std::vector<Pose> corrections;
    for (int t = 0; t < n; ++t) {
        metrics::TruthRow r;
        r.frame = t;
        r.pose = r.intended = {3.0 * t, 0, 0};
        rows.push_back(r);
        corrections.push_back({-6.0, 0, 0});
    }
    const auto sc = metrics::score_plan(rows, corrections, kSize);
    ASSERT_TRUE(sc);
    EXPECT_NEAR(sc->true_jitter_px, 0.0, 1e-9);
    EXPECT_NEAR(sc->follow_error_px, 0.0, 1e-9);
    EXPECT_NEAR(sc->crop, 313.5 / 319.5, 1e-12);
}

TEST(GaussianPath, CentredWindowPassesAConstantPanExactly) {
    std::vector<RigidTransform> raw;
    for (int t = 0; t < 100; ++t) raw.push_back({3.0 * t, -1.0 * t, 0.001 * t});
    const auto out = bench::gaussian_path(raw, 15, 15, 15, bench::WindowEdge::Symmetric);
    for (int t = 0; t < 100; ++t) {
        EXPECT_NEAR(out[t].dx_px, 3.0 * t, 1e-9) << t;
        EXPECT_NEAR(out[t].dy_px, -1.0 * t, 1e-9) << t;
        EXPECT_NEAR(out[t].angle_rad, 0.001 * t, 1e-12) << t;
    }
}

TEST(GaussianPath, CausalWindowLagsAPanByTheMeanOfAHalfGaussian) {
    // A one-sided Gaussian of sigma 15 (past 45 frames) lags a ramp by the
    // mean age of its weights: sigma sqrt(2/pi) = 11.97 frames for the
    // untruncated half-Gaussian, a little less truncated at 3 sigma and
    // discretised (11.5..11.9).
    std::vector<RigidTransform> raw;
    for (int t = 0; t < 200; ++t) raw.push_back({1.0 * t, 0, 0});
    const auto out = bench::gaussian_path(raw, 15, 45, 0, bench::WindowEdge::Renormalise);
    const double lag = raw[150].dx_px - out[150].dx_px;
    EXPECT_GT(lag, 11.5);
    EXPECT_LT(lag, 11.97);
}

TEST(GaussianPath, VidstabKernelIsItsExpMinusDSquaredOverHalfSmoothingSquared) {
    // vid.stab: exp(-(i - mu)^2 / (mu / 2)^2), mu = smoothing = 15.
    const double s = bench::vidstab_sigma(15);
    for (int d : {0, 3, 7, 15})
        EXPECT_NEAR(bench::gaussian_weight(d, s), std::exp(-d * d / (7.5 * 7.5)), 1e-12) << d;
}
