#include <gtest/gtest.h>

#include <cmath>

#include "path_metrics.hpp"
#include "smoothing/kalman_smoother.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;

namespace {

std::vector<RigidTransform> run(KalmanSmoother& k, const std::vector<RigidTransform>& path) {
    std::vector<RigidTransform> out;
    for (const auto& p : path) {
        k.push(p);
        auto s = k.pop_smoothed();
        EXPECT_TRUE(s.has_value());  // causal: every push pops at once
        out.push_back(s.value_or(RigidTransform{}));
    }
    return out;
}

// RMS of a path's deviation from a reference path, x component, skipping warm-up.
double rms_x(const std::vector<RigidTransform>& a, const std::vector<RigidTransform>& b, int skip) {
    double s = 0;
    int n = 0;
    for (std::size_t i = skip; i < a.size(); ++i, ++n) s += std::pow(a[i].dx_px - b[i].dx_px, 2);
    return std::sqrt(s / n);
}

}  // namespace

TEST(KalmanSmoother, IsCausal) {
    EXPECT_EQ(KalmanSmoother({}).lookahead_frames(), 0);
}

TEST(KalmanSmoother, ZeroMotionGivesZeroPath) {
    KalmanSmoother k({});
    for (const auto& s : run(k, std::vector<RigidTransform>(50))) EXPECT_TRUE(s.is_identity());
}

TEST(KalmanSmoother, ReducesJitterAroundThePan) {
    synth::ShakeProfile profile;
    profile.jitter_px = 4.0;
    profile.jitter_deg = 0.5;
    profile.correlation_frames = 1.0;
    profile.pan_px_per_frame = {1.0, 0.0};
    const int n = 300;
    const auto raw = synth::camera_path(profile, n);
    KalmanSmoother k({});
    const auto smoothed = run(k, raw);
    std::vector<double> raw_x, smooth_x;
    for (int i = 30; i < n; ++i) {
        raw_x.push_back(raw[i].dx_px);
        smooth_x.push_back(smoothed[i].dx_px);
    }
    const double before = test::high_pass_rms(raw_x, 5);
    const double after = test::high_pass_rms(smooth_x, 5);
    EXPECT_LT(after, before / 3.0) << "before " << before << " after " << after;
}

TEST(KalmanSmoother, FollowsConstantPanWithoutDrift) {
    std::vector<RigidTransform> pan;
    for (int i = 0; i < 400; ++i) pan.push_back({2.5 * i, -1.0 * i, 0.001 * i});
    KalmanSmoother k({});
    const auto s = run(k, pan);
    // After the start-up transient, the smoothed path sits on the pan.
    for (int i = 200; i < 400; ++i) {
        EXPECT_NEAR(s[i].dx_px, pan[i].dx_px, 0.05);
        EXPECT_NEAR(s[i].dy_px, pan[i].dy_px, 0.05);
        EXPECT_NEAR(s[i].angle_rad, pan[i].angle_rad, 1e-4);
    }
}

TEST(KalmanSmoother, MoreMeasurementNoiseSmoothsMore) {
    synth::ShakeProfile profile;
    profile.correlation_frames = 0.5;
    const auto raw = synth::camera_path(profile, 300);
    const auto intended = synth::intended_path(profile, 300);
    KalmanOptions light, heavy;
    light.measurement_noise = 0.5;
    heavy.measurement_noise = 50.0;
    KalmanSmoother kl(light), kh(heavy);
    EXPECT_LT(rms_x(run(kh, raw), intended, 30), rms_x(run(kl, raw), intended, 30));
}

TEST(KalmanSmoother, ResetRestartsAtTheMeasurement) {
    KalmanSmoother k({});
    run(k, {{10, 10, 0}, {20, 20, 0}});
    k.reset();
    k.push({-5, 3, 0.1});
    auto s = k.pop_smoothed();
    ASSERT_TRUE(s);
    EXPECT_DOUBLE_EQ(s->dx_px, -5);
    EXPECT_DOUBLE_EQ(s->dy_px, 3);
}

TEST(KalmanSmoother, RejectsNonPositiveNoise) {
    KalmanOptions bad;
    bad.process_noise = 0;
    EXPECT_THROW(KalmanSmoother{bad}, std::invalid_argument);
}

TEST(KalmanSmoother, FixedLagHoldsLookaheadAndDrains) {
    KalmanSmoother k({}, 5);
    EXPECT_EQ(k.lookahead_frames(), 5);
    int popped = 0;
    for (int i = 0; i < 30; ++i) {
        k.push({double(i), 0, 0});
        while (k.pop_smoothed()) ++popped;
        EXPECT_EQ(popped, std::max(0, i + 1 - 5));
    }
    k.drain();
    while (k.pop_smoothed()) ++popped;
    EXPECT_EQ(popped, 30);
}

TEST(KalmanSmoother, LookaheadSmoothsMoreAndLagsLess) {
    // Jitter alone, and a pan starting from rest alone: a fixed-lag smoother
    // of 5 frames (with 4x the process noise) beats the causal default on
    // both, which no causal setting can (docs/smoothing.md).
    auto run_all = [](const KalmanOptions& o, int lookahead,
                      const std::vector<RigidTransform>& raw) {
        KalmanSmoother k(o, lookahead);
        std::vector<double> out;
        for (const auto& p : raw) {
            k.push(p);
            while (auto s = k.pop_smoothed()) out.push_back(s->dx_px);
        }
        k.drain();
        while (auto s = k.pop_smoothed()) out.push_back(s->dx_px);
        return out;
    };
    synth::ShakeProfile profile;
    profile.jitter_px = 4.0;
    profile.correlation_frames = 1.0;
    const auto jitter = synth::camera_path(profile, 300);
    std::vector<RigidTransform> pan(200);
    for (int i = 100; i < 200; ++i) pan[i].dx_px = 3.0 * (i - 100);

    const KalmanOptions causal_options;
    KalmanOptions lag_options;
    lag_options.process_noise = 4 * causal_options.process_noise;
    const auto causal_j = run_all(causal_options, 0, jitter),
               lag_j = run_all(lag_options, 5, jitter);
    const auto causal_p = run_all(causal_options, 0, pan), lag_p = run_all(lag_options, 5, pan);
    ASSERT_EQ(lag_j.size(), jitter.size());
    ASSERT_EQ(lag_p.size(), pan.size());
    EXPECT_LT(test::high_pass_rms(lag_j, 5), test::high_pass_rms(causal_j, 5));
    double lag_causal = 0, lag_fixed = 0;
    for (int i = 0; i < 200; ++i) {
        lag_causal = std::max(lag_causal, std::fabs(causal_p[i] - pan[i].dx_px));
        lag_fixed = std::max(lag_fixed, std::fabs(lag_p[i] - pan[i].dx_px));
    }
    EXPECT_LT(lag_fixed, lag_causal / 2) << lag_fixed << " vs " << lag_causal;
}
