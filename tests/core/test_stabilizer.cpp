#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "disstab/stabilizer.hpp"
#include "path_metrics.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;

using disstab::test::high_pass_rms;

TEST(Stabilizer, OneFrameComesOutUncorrected) {
    Stabilizer stab({});
    stab.push(synth::textured_image({320, 240}, 1), LumaSource::Grey);
    auto r = stab.pop();
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->analysed);
    EXPECT_TRUE(r->correction.is_identity());
    EXPECT_FALSE(stab.pop());
    EXPECT_EQ(stab.latency_frames(), 0);
}

TEST(Stabilizer, ReducesShakeOfASyntheticSequence) {
    synth::SyntheticScene scene({480, 360}, 4);
    scene.add_object({cv::Rect2d(60, 40, 90, 80), cv::Point2d(3, 1.5), 9});
    synth::ShakeProfile profile;
    profile.jitter_px = 4.0;
    profile.jitter_deg = 0.5;
    profile.correlation_frames = 1.0;
    profile.pan_px_per_frame = {0.8, 0.3};
    const int n = 90;
    const auto poses = synth::camera_path(profile, n);

    Stabilizer stab({});
    std::vector<double> in_x, in_y, in_a, out_x, out_y, out_a;
    for (int i = 0; i < n; ++i) {
        stab.push(scene.render(poses[i], i), LumaSource::Grey);
        auto r = stab.pop();
        ASSERT_TRUE(r);
        // Where the output shows the plane: the correction applied on top of the pose.
        const RigidTransform shown = compose(r->correction, poses[i]);
        in_x.push_back(poses[i].dx_px);
        in_y.push_back(poses[i].dy_px);
        in_a.push_back(poses[i].angle_rad);
        out_x.push_back(shown.dx_px);
        out_y.push_back(shown.dy_px);
        out_a.push_back(shown.angle_rad);
    }
    const double gain_x = high_pass_rms(in_x, 5) / high_pass_rms(out_x, 5);
    const double gain_y = high_pass_rms(in_y, 5) / high_pass_rms(out_y, 5);
    const double gain_a = high_pass_rms(in_a, 5) / high_pass_rms(out_a, 5);
    EXPECT_GT(gain_x, 3.0);
    EXPECT_GT(gain_y, 3.0);
    EXPECT_GT(gain_a, 3.0);
}

TEST(Stabilizer, RgbaAndGreyGiveTheSameMotion) {
    synth::SyntheticScene scene({320, 240}, 12, /*colour=*/true);
    const RigidTransform p0{0, 0, 0}, p1{3.0, -2.0, rad_from_deg(0.5)};
    const cv::Mat bgr0 = scene.render(p0, 0), bgr1 = scene.render(p1, 1);
    cv::Mat bgra0, bgra1, rgba0, rgba1;
    cv::cvtColor(bgr0, bgra0, cv::COLOR_BGR2BGRA);
    cv::cvtColor(bgr1, bgra1, cv::COLOR_BGR2BGRA);
    cv::cvtColor(bgr0, rgba0, cv::COLOR_BGR2RGBA);
    cv::cvtColor(bgr1, rgba1, cv::COLOR_BGR2RGBA);
    StabilizerConfig cfg;
    cfg.smoother = SmootherKind::None;
    Stabilizer a(cfg), b(cfg);
    a.push(bgra0, LumaSource::BGRA);
    a.pop();
    a.push(bgra1, LumaSource::BGRA);
    b.push(rgba0, LumaSource::RGBA);
    b.pop();
    b.push(rgba1, LumaSource::RGBA);
    const auto ra = a.pop(), rb = b.pop();
    ASSERT_TRUE(ra && rb);
    const RigidTransform truth = synth::motion_between(p0, p1);
    EXPECT_NEAR(ra->estimate.motion.dx_px, truth.dx_px, 0.15);
    EXPECT_NEAR(rb->estimate.motion.dx_px, truth.dx_px, 0.15);
    EXPECT_NEAR(ra->estimate.motion.dy_px, rb->estimate.motion.dy_px, 1e-6);
}

TEST(Stabilizer, TooSmallFramesPassWithOneWarning) {
    int warnings = 0;
    Stabilizer stab({}, [&](LogLevel level, const std::string&) {
        if (level == LogLevel::Warning) ++warnings;
    });
    for (int i = 0; i < 5; ++i) {
        stab.push(synth::textured_image({40, 30}, i), LumaSource::Grey);
        auto r = stab.pop();
        ASSERT_TRUE(r);
        EXPECT_FALSE(r->analysed);
        EXPECT_TRUE(r->correction.is_identity());
    }
    EXPECT_EQ(warnings, 1);
}

TEST(Stabilizer, ResetRestartsThePath) {
    synth::SyntheticScene scene({320, 240}, 2);
    Stabilizer stab({});
    for (int i = 0; i < 5; ++i) {
        stab.push(scene.render({3.0 * i, 0, 0}, i), LumaSource::Grey);
        stab.pop();
    }
    stab.reset();
    stab.push(scene.render({40, 0, 0}, 6), LumaSource::Grey);
    auto r = stab.pop();
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->analysed);
    EXPECT_TRUE(r->raw_path.is_identity());
    EXPECT_TRUE(r->correction.is_identity());
}

TEST(Stabilizer, RetuningKeepsThePathRebuildingResetsIt) {
    synth::SyntheticScene scene({320, 240}, 2);
    Stabilizer stab({});
    for (int i = 0; i < 4; ++i) {
        stab.push(scene.render({2.0 * i, 0, 0}, i), LumaSource::Grey);
        stab.pop();
    }
    StabilizerConfig tuned = stab.config();
    tuned.kalman.measurement_noise = 9.0;
    stab.configure(tuned);
    stab.push(scene.render({8.0, 0, 0}, 4), LumaSource::Grey);
    auto r = stab.pop();
    ASSERT_TRUE(r && r->analysed);
    EXPECT_NEAR(r->raw_path.dx_px, 8.0, 0.2);

    StabilizerConfig rescaled = stab.config();
    rescaled.analysis_scale = 0.25;
    stab.configure(rescaled);
    stab.push(scene.render({10.0, 0, 0}, 5), LumaSource::Grey);
    r = stab.pop();
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->analysed);
}

TEST(Stabilizer, RejectsMismatchedInput) {
    Stabilizer stab({});
    EXPECT_THROW(stab.push(cv::Mat(10, 10, CV_8UC3), LumaSource::Grey), std::invalid_argument);
    EXPECT_THROW(stab.push(cv::Mat(10, 10, CV_8UC1), LumaSource::RGBA), std::invalid_argument);
}

namespace {

// Raw-path error at the last frame of a tripod-like sequence (jitter about a
// fixed pose) with sensor noise, for one compensation mode.
double final_path_error(CompensationKind kind, int* reanchors) {
    synth::SyntheticScene scene({320, 240}, 14);
    synth::ShakeProfile profile;
    profile.jitter_px = 3.0;
    profile.jitter_deg = 0.3;
    profile.seed = 5;
    const int n = 80;
    const auto poses = synth::camera_path(profile, n);
    StabilizerConfig config;
    config.smoother = SmootherKind::None;
    config.compensation = kind;
    Stabilizer stab(config);
    cv::RNG rng(9);
    RigidTransform last;
    *reanchors = 0;
    for (int i = 0; i < n; ++i) {
        cv::Mat f = scene.render(poses[i], i), noise(f.size(), CV_16S);
        rng.fill(noise, cv::RNG::NORMAL, 0, 6);
        cv::Mat noisy;
        cv::add(f, noise, noisy, cv::noArray(), CV_8U);
        stab.push(noisy, LumaSource::Grey);
        const FrameResult r = *stab.pop();
        if (r.reanchored && i > 0) ++*reanchors;
        last = r.raw_path;
    }
    // The raw path maps frame 0 into frame n-1: the true motion between them.
    const RigidTransform truth = synth::motion_between(poses[0], poses[n - 1]);
    return std::hypot(last.dx_px - truth.dx_px, last.dy_px - truth.dy_px);
}

}  // namespace

TEST(Stabilizer, ReferenceCompensationDoesNotDrift) {
    int reanchors_ref = 0, reanchors_f2f = 0;
    const double ref = final_path_error(CompensationKind::Reference, &reanchors_ref);
    const double f2f = final_path_error(CompensationKind::FrameToFrame, &reanchors_f2f);
    EXPECT_EQ(reanchors_ref, 0);
    EXPECT_LT(ref, 0.1) << "reference " << ref << " frame-to-frame " << f2f;
    EXPECT_LT(ref, f2f);
}

TEST(Stabilizer, ReferenceReanchorsWhenThePanLeavesIt) {
    synth::SyntheticScene scene({320, 240}, 14);
    StabilizerConfig config;
    config.smoother = SmootherKind::None;
    config.compensation = CompensationKind::Reference;
    Stabilizer stab(config);
    int reanchors = 0;
    RigidTransform last;
    for (int i = 0; i < 40; ++i) {
        stab.push(scene.render({4.0 * i, 0, 0}, i), LumaSource::Grey);  // 160 px in all
        const FrameResult r = *stab.pop();
        if (r.reanchored && i > 0) ++reanchors;
        last = r.raw_path;
    }
    EXPECT_GE(reanchors, 2);  // 20% of 240 px = 48 px per anchor
    EXPECT_NEAR(last.dx_px, 4.0 * 39, 0.5);
}

TEST(Stabilizer, CorrectionLimitsClampEachComponent) {
    synth::SyntheticScene scene({320, 240}, 3);
    StabilizerConfig config;
    config.kalman.process_noise = 1e-6;  // hold still: the correction grows with the pan
    config.kalman.adaptive = false;
    config.limits.max_shift_x_px = 5.0;
    config.limits.max_shift_y_px = 5.0;
    config.limits.max_angle_deg = 0.2;
    Stabilizer stab(config);
    bool any_limited = false;
    for (int i = 0; i < 20; ++i) {
        stab.push(scene.render({3.0 * i, -2.0 * i, rad_from_deg(0.1 * i)}, i), LumaSource::Grey);
        const FrameResult r = *stab.pop();
        EXPECT_LE(std::fabs(r.correction.dx_px), 5.0 + 1e-9);
        EXPECT_LE(std::fabs(r.correction.dy_px), 5.0 + 1e-9);
        EXPECT_LE(std::fabs(deg_from_rad(r.correction.angle_rad)), 0.2 + 1e-9);
        any_limited |= r.limited;
    }
    EXPECT_TRUE(any_limited);
}

TEST(Stabilizer, SceneCutHoldsThePathInsteadOfSwinging) {
    // Shaky clip of one scene, a hard cut to another: the cut's "motion" is
    // not trusted, the path holds and the correction does not jump.
    synth::SyntheticScene a({320, 240}, 1), b({320, 240}, 2);
    synth::ShakeProfile profile;
    profile.jitter_px = 3.0;
    const auto poses = synth::camera_path(profile, 30);
    for (MethodKind method : {MethodKind::KMeans, MethodKind::Block, MethodKind::Phase,
                              MethodKind::Harris, MethodKind::Anisotropy}) {
        StabilizerConfig config;
        config.method = method;
        Stabilizer stab(config);
        RigidTransform before;
        for (int i = 0; i < 30; ++i) {
            const synth::SyntheticScene& scene = i < 15 ? a : b;
            stab.push(scene.render(poses[i], i), LumaSource::Grey);
            const FrameResult r = *stab.pop();
            if (i == 14) before = r.correction;
            if (i == 15) {
                EXPECT_FALSE(r.estimate.ok) << "method " << int(method);
                EXPECT_TRUE(r.estimate.motion.is_identity());
                EXPECT_LT(std::hypot(r.correction.dx_px - before.dx_px,
                                     r.correction.dy_px - before.dy_px),
                          2.0)
                    << "method " << int(method);
            }
        }
    }
}
