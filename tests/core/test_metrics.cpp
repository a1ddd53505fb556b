// disstab-metrics (src/metrics): known answers on synthetic clips rendered
// in memory with the project's synthetic scene, and on exact paths.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "disstab/rigid_transform.hpp"
#include "metrics/analyser.hpp"
#include "metrics/features.hpp"
#include "metrics/report.hpp"
#include "metrics/video.hpp"
#include "synthetic/synthetic_scene.hpp"

namespace m = disstab::metrics;
using disstab::RigidTransform;

namespace {

const cv::Size kSize(320, 240);
constexpr double kPi = 3.14159265358979323846;

// x jitter: A sin(2 pi t / period + phase), a high frequency for period 5.
double sine(double amplitude, int t, double period = 5.0, double phase = 0.3) {
    return amplitude * std::sin(2 * kPi * t / period + phase);
}

std::vector<cv::Mat> render(const disstab::synth::SyntheticScene& scene,
                            const std::vector<RigidTransform>& poses) {
    std::vector<cv::Mat> frames;
    for (int i = 0; i < int(poses.size()); ++i) frames.push_back(scene.render(poses[i], i));
    return frames;
}

// Poses of a camera with sinusoidal jitter of amplitude `a_px` in x (and
// `a_deg` in rotation, a quarter period out of phase) on a steady view.
std::vector<RigidTransform> jitter_poses(int n, double a_px, double a_deg = 0.0) {
    std::vector<RigidTransform> poses(n);
    for (int t = 0; t < n; ++t) {
        poses[t].dx_px = sine(a_px, t);
        poses[t].angle_rad = disstab::rad_from_deg(sine(a_deg, t, 5.0, 0.3 + kPi / 2));
    }
    return poses;
}

// Warp every frame by the same 2x3 matrix (about the centre).
std::vector<cv::Mat> warp_all(const std::vector<cv::Mat>& frames, const cv::Matx23d& a) {
    std::vector<cv::Mat> out;
    for (const auto& f : frames) {
        cv::Mat w;
        cv::warpAffine(f, w, cv::Mat(a), f.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
        out.push_back(w);
    }
    return out;
}

cv::Matx23d scale_about_centre(double sx, double sy, cv::Size size) {
    const cv::Point2d c = m::pixel_centre(size);
    return {sx, 0, c.x - sx * c.x, 0, sy, c.y - sy * c.y};
}

std::vector<cv::Matx33d> translation_path(const std::vector<double>& x) {
    std::vector<cv::Matx33d> inter;
    for (std::size_t t = 1; t < x.size(); ++t)
        inter.push_back(cv::Matx33d(1, 0, x[t] - x[t - 1], 0, 1, 0, 0, 0, 1));
    return m::accumulate_path(inter);
}

std::string temp_dir() {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("disstab-test-metrics-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return dir.string();
}

}  // namespace

// ---- Exact paths -----------------------------------------------------------

TEST(MetricsPath, AccumulatesInterFrameHomographies) {
    const cv::Matx33d a(1, 0, 2, 0, 1, -1, 0, 0, 1);
    const auto path = m::accumulate_path({a, a, a});
    ASSERT_EQ(path.size(), 4u);
    EXPECT_DOUBLE_EQ(path[0](0, 2), 0.0);
    EXPECT_NEAR(path[3](0, 2), 6.0, 1e-12);
    EXPECT_NEAR(path[3](1, 2), -3.0, 1e-12);
}

TEST(MetricsPath, LowFrequencyEnergyRatioOfSinusoids) {
    std::vector<double> slow, fast;
    for (int t = 0; t < 60; ++t) {
        slow.push_back(std::sin(2 * kPi * 2 * t / 60.0));   // bin 2
        fast.push_back(std::sin(2 * kPi * 20 * t / 60.0));  // bin 20
    }
    EXPECT_NEAR(*m::low_frequency_energy_ratio(slow), 1.0, 1e-9);
    EXPECT_NEAR(*m::low_frequency_energy_ratio(fast), 0.0, 1e-9);
    EXPECT_FALSE(m::low_frequency_energy_ratio(std::vector<double>(11, 0.0)));
    // Motionless: 1, not 0/0.
    EXPECT_DOUBLE_EQ(*m::low_frequency_energy_ratio(std::vector<double>(30, 2.0)), 1.0);
}

TEST(MetricsPath, MatchingNoiseOnAStillPathScoresOne) {
    cv::RNG rng(3);
    std::vector<cv::Matx33d> noisy, shaky;
    for (int t = 0; t < 60; ++t) {
        noisy.push_back(cv::Matx33d(1, 0, rng.gaussian(0.03), 0, 1, rng.gaussian(0.03), 0, 0, 1));
        shaky.push_back(cv::Matx33d(1, 0, rng.gaussian(2.0), 0, 1, rng.gaussian(2.0), 0, 0, 1));
    }
    // Path positions are the noise itself (no accumulation): white noise.
    EXPECT_DOUBLE_EQ(m::stability_score(noisy)->translation, 1.0);
    EXPECT_LT(m::stability_score(shaky)->translation, 0.5);
    // The floor scales with the working resolution.
    const auto f = m::still_floor({1280, 720}, 0.5);
    EXPECT_DOUBLE_EQ(f.translation_px, 0.2);
    EXPECT_NEAR(f.rotation_rad, 0.2 / std::hypot(640.0, 360.0), 1e-15);
}

TEST(MetricsPath, SteadyPathScoresOneAndHasNoJitter) {
    const auto path = m::accumulate_path(std::vector<cv::Matx33d>(59, cv::Matx33d::eye()));
    const auto s = m::stability_score(path);
    ASSERT_TRUE(s);
    EXPECT_DOUBLE_EQ(s->mean, 1.0);
    const auto j = m::high_pass_corner_rms(path, kSize);
    ASSERT_TRUE(j);
    EXPECT_DOUBLE_EQ(j->rms_px, 0.0);
    EXPECT_EQ(j->frames_used, 60 - 30);
}

TEST(MetricsPath, SinusoidalJitterHasItsAnalyticRms) {
    const double a = 3.0;
    std::vector<double> x;
    for (int t = 0; t < 60; ++t) x.push_back(sine(a, t));
    const auto path = translation_path(x);
    const auto j = m::high_pass_corner_rms(path, kSize);
    ASSERT_TRUE(j);
    EXPECT_NEAR(j->rms_px, a / std::sqrt(2.0), 0.05 * a / std::sqrt(2.0));
    const auto s = m::stability_score(path);
    ASSERT_TRUE(s);
    EXPECT_LT(s->translation, 0.5);
}

TEST(MetricsPath, SlowPanIsStableAndHasNoJitter) {
    std::vector<double> x;
    for (int t = 0; t < 60; ++t) x.push_back(0.8 * t);
    const auto path = translation_path(x);
    // A ramp is not periodic: its DFT falls off as 1/k^2, and the lowest
    // five of 30 bins hold ~89% of the energy (sum 1/k^2, k=1..5 over 1..30).
    EXPECT_GT(m::stability_score(path)->translation, 0.85);
    EXPECT_LT(m::high_pass_corner_rms(path, kSize)->rms_px, 1e-9);
    EXPECT_LT(m::low_pass_corner_rms(path, kSize)->rms_px, 15.0);  // the pan itself, mean removed
}

TEST(MetricsPath, CroppingAndDistortionFromKnownTransforms) {
    const cv::Point2d c = m::pixel_centre(kSize);
    auto h = [&](double sx, double sy, double angle) {
        const double cs = std::cos(angle), sn = std::sin(angle);
        const cv::Matx33d a(sx * cs, -sy * sn, 0, sx * sn, sy * cs, 0, 0, 0, 1);
        const cv::Matx33d to(1, 0, c.x, 0, 1, c.y, 0, 0, 1), from(1, 0, -c.x, 0, 1, -c.y, 0, 0, 1);
        return to * a * from;
    };
    const auto zoom = m::crop_distortion(h(1.25, 1.25, 0));
    EXPECT_NEAR(zoom.cropping, 0.8, 1e-12);
    EXPECT_NEAR(zoom.distortion, 1.0, 1e-12);
    // sqrt|det| is unaffected by rotation (sqrt(M00 M11) would be cos-scaled).
    const auto rotated = m::crop_distortion(h(1.1, 1.1, 0.3));
    EXPECT_NEAR(rotated.cropping, 1 / 1.1, 1e-12);
    EXPECT_NEAR(rotated.distortion, 1.0, 1e-12);
    EXPECT_NEAR(m::crop_distortion(h(1.0, 1.2, 0)).distortion, 1 / 1.2, 1e-12);
    EXPECT_DOUBLE_EQ(m::crop_distortion(h(0.9, 0.9, 0)).cropping, 1.0);  // clipped
    EXPECT_DOUBLE_EQ(m::crop_distortion(cv::Matx33d::eye()).cropping, 1.0);
}

// ---- PSNR / ITF --------------------------------------------------------------

TEST(MetricsImage, PsnrOfIdenticalFramesIsCapped) {
    const cv::Mat a = disstab::synth::textured_image(kSize, 3);
    EXPECT_DOUBLE_EQ(m::psnr_db(a, a), m::kPsnrCapDb);
    EXPECT_DOUBLE_EQ(m::psnr_db(a, a.clone(), 0.8, 60.0), 60.0);
    cv::Mat b = a.clone();
    b.setTo(0);
    EXPECT_LT(m::psnr_db(a, b), 20.0);
    // Differences outside the centre crop do not count.
    cv::Mat c = a.clone();
    c(cv::Rect(0, 0, 10, kSize.height)).setTo(0);
    EXPECT_DOUBLE_EQ(m::psnr_db(a, c, 0.8), m::kPsnrCapDb);
    EXPECT_LT(m::psnr_db(a, c, 1.0), m::kPsnrCapDb);
    // Colour frames are compared on their luma.
    cv::Mat colour;
    cv::cvtColor(a, colour, cv::COLOR_GRAY2BGR);
    EXPECT_DOUBLE_EQ(m::psnr_db(colour, colour), m::kPsnrCapDb);
}

TEST(MetricsImage, JitteredClipHasLowerItf) {
    disstab::synth::SyntheticScene scene(kSize, 5);
    std::vector<RigidTransform> pan(30), shaky(30);
    for (int t = 0; t < 30; ++t) {
        pan[t].dx_px = 0.5 * t;
        shaky[t] = pan[t];
        shaky[t].dx_px += sine(3.0, t);
        shaky[t].dy_px += sine(2.0, t, 7.0);
    }
    const auto steady_itf = m::itf_db(render(scene, pan));
    const auto shaky_itf = m::itf_db(render(scene, shaky));
    ASSERT_TRUE(steady_itf && shaky_itf);
    EXPECT_GT(*steady_itf, *shaky_itf + 3.0);
}

// ---- Whole clips through the analyser (SIFT) ---------------------------------

TEST(MetricsClip, SteadyClipIsPerfect) {
    const cv::Mat frame = disstab::synth::textured_image(kSize, 11);
    const std::vector<cv::Mat> clip(40, frame);
    const m::Report r = m::analyse(clip, clip);
    EXPECT_EQ(r.frames, 40);
    EXPECT_EQ(r.inter_frame_failures, 0);
    ASSERT_TRUE(r.stability);
    EXPECT_GT(r.stability->mean, 0.95);
    ASSERT_TRUE(r.residual_jitter_px);
    EXPECT_LT(*r.residual_jitter_px, 0.05);
    ASSERT_TRUE(r.itf_db);
    EXPECT_DOUBLE_EQ(*r.itf_db, m::kPsnrCapDb);
    ASSERT_TRUE(r.itf_gain_db);
    EXPECT_DOUBLE_EQ(*r.itf_gain_db, 0.0);
    ASSERT_TRUE(r.cropping_mean && r.cropping_min && r.distortion_min);
    EXPECT_NEAR(*r.cropping_mean, 1.0, 1e-3);
    EXPECT_NEAR(*r.cropping_min, 1.0, 1e-3);
    EXPECT_NEAR(*r.distortion_min, 1.0, 1e-3);
    EXPECT_FALSE(r.true_residual_jitter_px);  // no truth given
    EXPECT_FALSE(r.estimation);
}

TEST(MetricsClip, StaticSceneWithSensorNoiseIsStable) {
    disstab::synth::SyntheticScene scene(kSize, 12);
    const cv::Mat base = scene.render({}, 0);
    cv::RNG rng(5);
    std::vector<cv::Mat> clip;
    for (int t = 0; t < 40; ++t) {
        cv::Mat noise(kSize, CV_16S), f;
        rng.fill(noise, cv::RNG::NORMAL, 0, 2.0);
        base.convertTo(f, CV_16S);
        f += noise;
        f.convertTo(f, CV_8U);
        clip.push_back(f);
    }
    const m::Report r = m::analyse(clip);
    ASSERT_TRUE(r.stability && r.residual_jitter_px);
    EXPECT_GT(r.stability->mean, 0.95);
    EXPECT_LT(*r.residual_jitter_px, 0.05);
    EXPECT_GT(*r.itf_db, 35.0);
}

TEST(MetricsClip, SinusoidalJitterIsMeasured) {
    disstab::synth::SyntheticScene scene(kSize, 13);
    const double a = 3.0;
    const auto clip = render(scene, jitter_poses(60, a));
    const m::Report r = m::analyse(clip);
    EXPECT_EQ(r.inter_frame_failures, 0);
    ASSERT_TRUE(r.residual_jitter_px && r.stability);
    EXPECT_NEAR(*r.residual_jitter_px, a / std::sqrt(2.0), 0.15 * a / std::sqrt(2.0));
    EXPECT_LT(r.stability->translation, 0.5);
}

TEST(MetricsClip, TranslationAndRotationJitterScoresLow) {
    disstab::synth::SyntheticScene scene(kSize, 14);
    const double a = 3.0, a_deg = 0.6;
    const auto clip = render(scene, jitter_poses(60, a, a_deg));
    const m::Report r = m::analyse(clip);
    ASSERT_TRUE(r.stability && r.residual_jitter_px);
    EXPECT_LT(r.stability->mean, 0.5);
    EXPECT_LT(r.stability->rotation, 0.5);
    // Translation and rotation a quarter period apart: their energies add.
    // Every corner is at radius |c| from the centre.
    const double radius = cv::norm(m::pixel_centre(kSize));
    const double rot_px = radius * disstab::rad_from_deg(a_deg);
    const double expected = std::sqrt(a * a / 2 + rot_px * rot_px / 2);
    EXPECT_NEAR(*r.residual_jitter_px, expected, 0.15 * expected);
}

TEST(MetricsClip, ZoomCropsTwentyPercent) {
    disstab::synth::SyntheticScene scene(kSize, 15);
    const auto input = render(scene, jitter_poses(12, 2.0));
    const auto output = warp_all(input, scale_about_centre(1.25, 1.25, kSize));
    const m::Report r = m::analyse(output, input);
    ASSERT_TRUE(r.cropping_mean && r.distortion_min);
    EXPECT_EQ(r.input_output_failures, 0);
    EXPECT_NEAR(*r.cropping_mean, 0.8, 0.02);
    EXPECT_NEAR(*r.cropping_min, 0.8, 0.02);
    EXPECT_NEAR(*r.distortion_mean, 1.0, 0.02);
    EXPECT_GT(*r.distortion_min, 0.97);
}

TEST(MetricsClip, AnisotropicScalingIsDistortion) {
    disstab::synth::SyntheticScene scene(kSize, 16);
    const auto input = render(scene, jitter_poses(12, 2.0));
    const auto output = warp_all(input, scale_about_centre(1.0, 1.2, kSize));
    const m::Report r = m::analyse(output, input);
    ASSERT_TRUE(r.distortion_min && r.distortion_mean);
    EXPECT_NEAR(*r.distortion_mean, 1 / 1.2, 0.02);
    EXPECT_NEAR(*r.distortion_min, 1 / 1.2, 0.03);
    EXPECT_NEAR(*r.cropping_mean, 1 / std::sqrt(1.2), 0.02);
}

// ---- Robust registration: moving objects, failed and degenerate frames ----------

namespace {

// A steady or jittering background with a large, finely textured object
// pasted over ~40% of the frame: the object holds more keypoints than the
// background (it is the strongest texture), but the background covers more
// of the frame. Frame t: background seen through `camera[t]`, the object's
// top-left corner at `object[t]` (frame pixels, integers).
std::vector<cv::Mat> object_clip(const std::vector<RigidTransform>& camera,
                                 const std::vector<cv::Point>& object) {
    disstab::synth::SyntheticScene scene(kSize, 21);
    const cv::Size osize(176, 132);  // 30% of the width and height each side: 30% of the area
    cv::Mat texture = disstab::synth::textured_image(cv::Size(88, 66), 22);
    cv::resize(texture, texture, osize, 0, 0, cv::INTER_NEAREST);  // blocky: strong corners
    std::vector<cv::Mat> frames;
    for (std::size_t t = 0; t < camera.size(); ++t) {
        cv::Mat f = scene.render(camera[t], int(t));
        const cv::Rect r = cv::Rect(object[t], osize) & cv::Rect(cv::Point(), kSize);
        texture(cv::Rect(r.tl() - object[t], r.size())).copyTo(f(r));
        frames.push_back(f);
    }
    return frames;
}

// The object jitters (6 px x, 4 px y, high frequency) on top of a drift.
std::vector<cv::Point> jittering_object(int n) {
    std::vector<cv::Point> p;
    for (int t = 0; t < n; ++t)
        p.emplace_back(40 + t + int(std::lround(sine(6.0, t))),
                       50 + int(std::lround(sine(4.0, t, 3.0))));
    return p;
}

int keypoints_inside(const m::FrameFeatures& f, const cv::Rect& r) {
    int n = 0;
    for (const auto& p : f.points) n += r.contains(cv::Point(int(p.x), int(p.y)));
    return n;
}

}  // namespace

TEST(MetricsRobust, UsableTransformRejectsDegenerateFits) {
    const cv::Size size(640, 480);
    EXPECT_TRUE(m::usable_transform(cv::Matx33d::eye(), size));
    EXPECT_TRUE(m::usable_transform(cv::Matx33d(1.25, 0, -80, 0, 1.25, -60, 0, 0, 1), size));
    // Mild perspective (w 1..1.3 over the frame) is a real homography.
    EXPECT_TRUE(m::usable_transform(cv::Matx33d(1, 0, 0, 0, 1, 0, 0.3 / 640, 0, 1), size));
    // w = 2.5 at the right-hand corners: the horizon is near the frame.
    EXPECT_FALSE(m::usable_transform(cv::Matx33d(1, 0, 0, 0, 1, 0, 1.5 / 640, 0, 1), size));
    // w crosses zero inside the frame: corners map through infinity.
    EXPECT_FALSE(m::usable_transform(cv::Matx33d(1, 0, 0, 0, 1, 0, 0, -1.2 / 480, 1), size));
    // ... but the same matrix has no corner to blow up without a frame size.
    EXPECT_TRUE(m::usable_transform(cv::Matx33d(1, 0, 0, 0, 1, 0, 0, -1.2 / 480, 1), {}));
    EXPECT_FALSE(m::usable_transform(cv::Matx33d(1, 2, 0, 0.5, 1, 0, 0, 0, 1), size));  // singular
    EXPECT_FALSE(m::usable_transform(cv::Matx33d(-1, 0, 0, 0, 1, 0, 0, 0, 1), size));   // mirror
    EXPECT_FALSE(m::usable_transform(cv::Matx33d(8, 0, 0, 0, 1, 0, 0, 0, 1), size));  // 8:1 stretch
    EXPECT_FALSE(m::usable_transform(cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, 0), size));  // h22 = 0
    EXPECT_FALSE(m::usable_transform(
        cv::Matx33d(std::numeric_limits<double>::quiet_NaN(), 0, 0, 0, 1, 0, 0, 0, 1), size));

    const double c30 = std::cos(kPi / 6), s30 = std::sin(kPi / 6);
    EXPECT_TRUE(m::plausible_motion(cv::Matx33d(c30, -s30, 5, s30, c30, -3, 0, 0, 1), size));
    EXPECT_FALSE(
        m::plausible_motion(cv::Matx33d(0.5, -0.87, 0, 0.87, 0.5, 0, 0, 0, 1), size));  // 60°
    EXPECT_FALSE(m::plausible_motion(cv::Matx33d(3, 0, 0, 0, 3, 0, 0, 0, 1), size));
    EXPECT_FALSE(m::plausible_motion(cv::Matx33d(1, 0, 900, 0, 1, 0, 0, 0, 1), size));
}

// The camera is the motion that wins most grid cells (and keeps them over
// time), refitted on its own cells: not the object, not a compromise.
TEST(MetricsRobust, LargeMovingObjectDoesNotShakeASteadyBackground) {
    const int n = 45;
    const auto frames = object_clip(std::vector<RigidTransform>(n), jittering_object(n));
    // The scenario: the object covers ~30% of the frame (176x132 of 320x240)
    // but, being the strongest texture, holds most of ORB's strongest
    // keypoints (a count majority would follow it); even spread over the
    // grid it holds about as many matches as the background, so plain
    // RANSAC follows it on many frames.
    const cv::Rect object_rect(jittering_object(n)[10], cv::Size(176, 132));
    m::FeatureOptions strongest;
    strongest.detector = m::Detector::Orb;
    strongest.grid_cols = strongest.grid_rows = 1;
    const m::FrameFeatures g = m::FeatureMatcher(strongest).detect(frames[10]);
    EXPECT_GT(2 * keypoints_inside(g, object_rect), int(g.points.size()));

    for (const m::Detector d : {m::Detector::Sift, m::Detector::Orb}) {
        SCOPED_TRACE(m::detector_name(d));
        m::AnalyserOptions o;
        o.features.detector = d;
        const m::Report r = m::analyse(frames, frames, {}, nullptr, nullptr, o);
        EXPECT_EQ(r.inter_frame_failures, 0);
        ASSERT_TRUE(r.residual_jitter_px && r.stability);
        EXPECT_LT(*r.residual_jitter_px, 0.1);  // the object's jitter would be ~5 px
        EXPECT_GT(r.stability->mean, 0.95);
        for (int t = 1; t < n; ++t) {
            const cv::Matx33d& h = r.per_frame[t].inter.h;
            EXPECT_NEAR(h(0, 2), 0.0, 0.1) << "frame " << t;
            EXPECT_NEAR(h(1, 2), 0.0, 0.1) << "frame " << t;
        }
    }
}

TEST(MetricsRobust, SteadyObjectDoesNotHideBackgroundJitter) {
    // The reverse: the camera jitters (3 px in x), the object stays put in
    // the frame (a logo, a subject the operator tracks perfectly).
    const int n = 45;
    const double a = 3.0;
    const auto frames = object_clip(jitter_poses(n, a), std::vector<cv::Point>(n, {80, 60}));
    const m::Report r = m::analyse(frames);
    EXPECT_EQ(r.inter_frame_failures, 0);
    ASSERT_TRUE(r.residual_jitter_px);
    EXPECT_NEAR(*r.residual_jitter_px, a / std::sqrt(2.0), 0.15 * a / std::sqrt(2.0));
}

TEST(MetricsRobust, FailedFramesCarryIdentityAndAreCounted) {
    // A still clip with a flat grey frame (no keypoints at all) and a frame
    // of white noise (only chance matches) in it: the four pairs touching
    // them fail, each counts as "no motion", and the path stays still.
    const cv::Mat frame = disstab::synth::textured_image(kSize, 23);
    std::vector<cv::Mat> clip(40, frame);
    clip[15] = cv::Mat(kSize, CV_8UC1, cv::Scalar(128));
    cv::Mat noise(kSize, CV_8UC1);
    cv::RNG(9).fill(noise, cv::RNG::UNIFORM, 0, 256);
    clip[25] = noise;
    const m::Report r = m::analyse(clip);
    EXPECT_EQ(r.inter_frame_failures, 4);
    for (int t : {15, 16, 25, 26}) {
        EXPECT_FALSE(r.per_frame[t].inter.ok) << "frame " << t;
        EXPECT_EQ(r.per_frame[t].inter.h, cv::Matx33d::eye()) << "frame " << t;
    }
    ASSERT_TRUE(r.residual_jitter_px && r.stability);
    EXPECT_LT(*r.residual_jitter_px, 0.05);
    EXPECT_GT(r.stability->mean, 0.95);
    for (const auto& p : r.path) {
        EXPECT_NEAR(p(0, 2), 0.0, 0.05);
        EXPECT_NEAR(p(1, 2), 0.0, 0.05);
    }
    bool noted = false;
    for (const auto& note : r.notes) noted |= note.find("4 output frame pair") != std::string::npos;
    EXPECT_TRUE(noted);
}

TEST(MetricsRobust, DegenerateInputOutputHomographyIsLeftOut) {
    // Ten frames zoomed 1.25x (C = 0.8) and two whose output is the input
    // under a strong perspective warp (w from 1 to 3 across the frame): the
    // registration of those two is near-singular for cropping purposes and
    // must not enter the means (its affine part alone would say "no crop").
    disstab::synth::SyntheticScene scene(kSize, 24);
    const auto input = render(scene, jitter_poses(12, 2.0));
    auto output = warp_all(input, scale_about_centre(1.25, 1.25, kSize));
    const cv::Matx33d keystone(1, 0, 0, 0, 1, 0, 2.0 / kSize.width, 0, 1);
    for (int t : {5, 9})
        cv::warpPerspective(input[t], output[t], cv::Mat(keystone), kSize, cv::INTER_LINEAR,
                            cv::BORDER_CONSTANT, 0);
    const m::Report r = m::analyse(output, input);
    EXPECT_EQ(r.input_output_failures, 2);
    EXPECT_FALSE(r.per_frame[5].input_to_output.ok);
    EXPECT_FALSE(r.per_frame[9].input_to_output.ok);
    ASSERT_TRUE(r.cropping_mean && r.cropping_min);
    EXPECT_NEAR(*r.cropping_mean, 0.8, 0.02);
    EXPECT_NEAR(*r.cropping_min, 0.8, 0.02);
}

// ---- Ground truth --------------------------------------------------------------

namespace {

// Truth of a steady intended camera with sinusoidal x jitter.
std::vector<m::TruthRow> jitter_truth(int n, double a) {
    std::vector<m::TruthRow> rows(n);
    for (int t = 0; t < n; ++t) {
        rows[t].frame = t;
        rows[t].pose.x_px = sine(a, t);
        rows[t].intended.x_px = 0.0;
        if (t > 0) rows[t].motion.x_px = sine(a, t) - sine(a, t - 1);
    }
    return rows;
}

std::string truth_csv(const std::vector<m::TruthRow>& rows) {
    std::ostringstream s;
    s << "frame,pose_x,pose_y,pose_theta_deg,intended_x,intended_y,intended_theta_deg,"
         "motion_dx,motion_dy,motion_dtheta_deg\n";
    for (const auto& r : rows)
        s << r.frame << ',' << r.pose.x_px << ',' << r.pose.y_px << ','
          << disstab::deg_from_rad(r.pose.theta_rad) << ',' << r.intended.x_px << ','
          << r.intended.y_px << ',' << disstab::deg_from_rad(r.intended.theta_rad) << ','
          << r.motion.x_px << ',' << r.motion.y_px << ','
          << disstab::deg_from_rad(r.motion.theta_rad) << '\n';
    return s.str();
}

}  // namespace

TEST(MetricsTruth, EstimationErrorOfKnownOffsets) {
    std::ostringstream truth, motion;
    truth << "frame,pose_x,pose_y,pose_theta_deg,intended_x,intended_y,intended_theta_deg,"
             "motion_dx,motion_dy,motion_dtheta_deg\n";
    motion << "frame,timestamp,dx,dy,dtheta,confidence,correction-x,correction-y,"
              "correction-theta,analysed\n";
    for (int t = 0; t < 20; ++t) {
        const double dx = t ? std::sin(t) : 0, dy = t ? std::cos(t) : 0, da = t ? 0.1 * t : 0;
        truth << t << ",0,0,0,0,0,0," << dx << ',' << dy << ',' << da << '\n';
        // Offsets (0.3, -0.4) px and 0.2 deg, except frame 0 (never compared).
        motion << t << ",0," << dx + (t ? 0.3 : 5) << ',' << dy - (t ? 0.4 : 5) << ','
               << da + (t ? 0.2 : 5) << ",1,0,0,0,1\n";
    }
    std::istringstream tin(truth.str()), min(motion.str());
    const auto tr = m::read_truth_csv(tin);
    const auto mo = m::read_motion_csv(min);
    ASSERT_EQ(tr.size(), 20u);
    ASSERT_EQ(mo.size(), 20u);
    EXPECT_TRUE(mo[3].has_correction);
    const auto e = m::estimation_error(tr, mo);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->frames, 19);
    EXPECT_NEAR(e->translation_rms_px, 0.5, 1e-6);
    EXPECT_NEAR(e->rotation_rms_deg, 0.2, 1e-6);
    EXPECT_NEAR(e->per_frame_px[7], 0.5, 1e-6);
    EXPECT_TRUE(std::isnan(e->per_frame_px[0]));
}

TEST(MetricsTruth, MalformedCsvIsRejected) {
    std::istringstream missing("frame,pose_x\n0,1\n");
    EXPECT_THROW(m::read_truth_csv(missing), std::runtime_error);
    std::istringstream bad("frame,dx,dy,dtheta\n0,1,zz,0\n");
    EXPECT_THROW(m::read_motion_csv(bad), std::runtime_error);
    std::istringstream empty("");
    EXPECT_THROW(m::read_motion_csv(empty), std::runtime_error);
    EXPECT_THROW(m::read_truth_csv_file("/nonexistent/truth.csv"), std::runtime_error);
}

TEST(MetricsTruth, TrueJitterFromCorrections) {
    const int n = 60;
    const double a = 3.0;
    const auto truth = jitter_truth(n, a);
    std::vector<m::MotionRow> none(n), perfect(n), half(n);
    for (int t = 0; t < n; ++t) {
        none[t].frame = perfect[t].frame = half[t].frame = t;
        none[t].has_correction = perfect[t].has_correction = half[t].has_correction = true;
        perfect[t].correction.x_px = -truth[t].pose.x_px;     // removes the jitter exactly
        half[t].correction.x_px = -0.5 * truth[t].pose.x_px;  // removes half of it
    }
    auto run = [&](const std::vector<m::MotionRow>& motion) {
        const auto shown =
            m::output_vs_intended(truth, m::corrections_as_matrices(motion, n, kSize), kSize);
        return std::make_pair(m::high_pass_corner_rms(shown, kSize)->rms_px,
                              m::low_pass_corner_rms(shown, kSize)->rms_px);
    };
    EXPECT_NEAR(run(none).first, a / std::sqrt(2.0), 0.05 * a / std::sqrt(2.0));
    EXPECT_NEAR(run(perfect).first, 0.0, 1e-9);
    EXPECT_NEAR(run(perfect).second, 0.0, 1e-9);
    EXPECT_NEAR(run(half).first, 0.5 * a / std::sqrt(2.0), 0.05 * a / std::sqrt(2.0));
}

TEST(MetricsTruth, FollowErrorOfADriftingOutput) {
    // The intended path pans; the output keeps a constant 5 px framing offset
    // (not an error) and drifts away from it by 0.1 px per frame (an error).
    const int n = 60;
    std::vector<m::TruthRow> truth(n);
    std::vector<m::MotionRow> motion(n);
    for (int t = 0; t < n; ++t) {
        truth[t].frame = motion[t].frame = t;
        truth[t].pose.x_px = truth[t].intended.x_px = 0.7 * t;
        motion[t].has_correction = true;
        motion[t].correction.x_px = 5.0 + 0.1 * t;
    }
    const auto shown =
        m::output_vs_intended(truth, m::corrections_as_matrices(motion, n, kSize), kSize);
    // The moving average keeps a ramp; frames 15..44 count; minus the mean:
    // 0.1 (t - 29.5), RMS 0.1 sqrt((30^2 - 1) / 12).
    EXPECT_NEAR(m::low_pass_corner_rms(shown, kSize)->rms_px, 0.1 * std::sqrt((900.0 - 1) / 12),
                1e-9);
    EXPECT_NEAR(m::high_pass_corner_rms(shown, kSize)->rms_px, 0.0, 1e-9);
}

TEST(MetricsTruth, AnalyserUsesTruthAndMotion) {
    disstab::synth::SyntheticScene scene(kSize, 17);
    const int n = 40;
    const double a = 3.0;
    const auto truth = jitter_truth(n, a);
    const auto clip = render(scene, jitter_poses(n, a));
    std::vector<m::MotionRow> motion(n);
    for (int t = 0; t < n; ++t) {
        motion[t].frame = t;
        motion[t].motion = truth[t].motion;
        motion[t].motion.x_px += 0.25;
        motion[t].has_correction = true;  // no correction applied: output == input
    }
    const m::Report r = m::analyse(clip, clip, {}, &truth, &motion);
    EXPECT_EQ(r.truth_source, m::TruthSource::TruthAndMotion);
    ASSERT_TRUE(r.true_residual_jitter_px && r.residual_jitter_px && r.follow_error_px);
    EXPECT_NEAR(*r.true_residual_jitter_px, a / std::sqrt(2.0), 0.1 * a / std::sqrt(2.0));
    EXPECT_NEAR(*r.true_residual_jitter_px, *r.residual_jitter_px, 0.15 * a);
    EXPECT_LT(*r.follow_error_px, 0.5);
    ASSERT_TRUE(r.estimation);
    EXPECT_NEAR(r.estimation->translation_rms_px, 0.25, 1e-9);
}

TEST(MetricsTruth, CleanRegistrationMeasuresTrueJitter) {
    // The clean video is the scene at the intended (steady) pose; the output
    // keeps a sinusoidal residual of amplitude 2 px.
    disstab::synth::SyntheticScene scene(kSize, 18);
    const int n = 40;
    const double a = 2.0;
    const auto clean = render(scene, std::vector<RigidTransform>(n));
    const auto output = render(scene, jitter_poses(n, a));
    const m::Report r = m::analyse(output, {}, clean);
    EXPECT_EQ(r.truth_source, m::TruthSource::Clean);
    EXPECT_EQ(r.clean_failures, 0);
    ASSERT_TRUE(r.true_residual_jitter_px && r.follow_error_px);
    EXPECT_NEAR(*r.true_residual_jitter_px, a / std::sqrt(2.0), 0.15 * a / std::sqrt(2.0));
    EXPECT_LT(*r.follow_error_px, 0.3);
}

// ---- The video-reading path ------------------------------------------------------

TEST(MetricsVideo, ReadsAnAviAndWritesJsonAndCsv) {
    const std::string dir = temp_dir();
    const std::string shaky = dir + "/shaky.avi", truth_path = dir + "/truth.csv";
    disstab::synth::SyntheticScene scene(kSize, 19, true);
    const int n = 30;
    const auto frames = render(scene, jitter_poses(n, 2.5));
    {
        cv::VideoWriter w(shaky, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                          30.0, kSize, true);
        ASSERT_TRUE(w.isOpened());
        for (const auto& f : frames) w.write(f);
    }
    {
        std::ofstream t(truth_path);
        t << truth_csv(jitter_truth(n, 2.5));
    }
    m::VideoJob job;
    job.output = shaky;
    job.input = shaky;
    job.truth = truth_path;
    job.max_frames = 25;
    job.options.jitter_radius = 5;  // a short clip
    const m::Report r = m::analyse_files(job);
    EXPECT_EQ(r.frames, 25);
    EXPECT_EQ(r.input_frames, 25);
    EXPECT_EQ(r.output_size, kSize);
    ASSERT_TRUE(r.stability && r.residual_jitter_px && r.cropping_mean && r.itf_gain_db);
    EXPECT_NEAR(*r.cropping_mean, 1.0, 0.01);
    EXPECT_DOUBLE_EQ(*r.itf_gain_db, 0.0);
    EXPECT_EQ(r.truth_source, m::TruthSource::TruthAndInput);
    ASSERT_TRUE(r.true_residual_jitter_px);
    EXPECT_NEAR(*r.true_residual_jitter_px, 2.5 / std::sqrt(2.0), 0.15 * 2.5 / std::sqrt(2.0));

    const std::string json = m::to_json(r, {shaky, shaky, "", truth_path, "", false, 1.5});
    EXPECT_NE(json.find("\"stability\": {"), std::string::npos);
    EXPECT_NE(json.find("\"estimation_error\": null"), std::string::npos);
    EXPECT_NE(json.find("\"clean\": null"), std::string::npos);
    std::ostringstream csv;
    m::write_csv(r, csv);
    std::istringstream lines(csv.str());
    std::string line;
    int rows = 0;
    while (std::getline(lines, line)) ++rows;
    EXPECT_EQ(rows, 26);  // header + 25 frames

    // Side by side: the same clip on both halves is "no change".
    const std::string sbs = dir + "/sbs.avi";
    {
        cv::VideoWriter w(sbs, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                          30.0, cv::Size(2 * kSize.width, kSize.height), true);
        ASSERT_TRUE(w.isOpened());
        for (int i = 0; i < 15; ++i) {
            cv::Mat both;
            cv::hconcat(frames[i], frames[i], both);
            w.write(both);
        }
    }
    m::VideoJob side;
    side.output = sbs;
    side.side_by_side = true;
    const m::Report rs = m::analyse_files(side);
    EXPECT_EQ(rs.frames, 15);
    EXPECT_EQ(rs.output_size, kSize);
    ASSERT_TRUE(rs.cropping_mean);
    EXPECT_NEAR(*rs.cropping_mean, 1.0, 0.01);
    std::filesystem::remove_all(dir);
}

TEST(MetricsVideo, UnreadableInputFailsClearly) {
    const std::string dir = temp_dir();
    m::VideoJob job;
    job.output = dir + "/missing.mp4";
    EXPECT_THROW(m::analyse_files(job), m::InputError);
    const std::string junk = dir + "/junk.mp4";
    std::ofstream(junk) << "this is not a video";
    job.output = junk;
    EXPECT_THROW(m::analyse_files(job), m::InputError);
    std::filesystem::remove_all(dir);
}

TEST(MetricsBlackBorder, CountsTheBandAtTheEdgeNotDarkTextureOrObjects) {
    // Texture 40..200, a 25-px black band on the left (MJPG-noisy: 0..10),
    // a black square inside the picture and isolated black pixels.
    cv::Mat grey(480, 640, CV_8UC1);
    cv::RNG rng(5);
    rng.fill(grey, cv::RNG::UNIFORM, 40, 200);
    cv::Mat band = grey(cv::Rect(0, 0, 25, 480));
    rng.fill(band, cv::RNG::UNIFORM, 0, 10);
    grey(cv::Rect(300, 200, 40, 40)).setTo(0);
    for (int i = 0; i < 200; ++i) grey.at<uchar>(rng.uniform(10, 470), rng.uniform(40, 630)) = 0;
    EXPECT_NEAR(disstab::metrics::black_border_fraction(grey), 25.0 / 640.0, 1e-3);
    cv::Mat clean(480, 640, CV_8UC1, cv::Scalar(128));
    EXPECT_DOUBLE_EQ(disstab::metrics::black_border_fraction(clean), 0.0);
}
