// src/trust/border_probe: the ring's residual motion against ground truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "../hard_scene_frames.hpp"
#include "disstab/config.hpp"
#include "estimators/block_matching_estimator.hpp"
#include "synthetic/synthetic_scene.hpp"
#include "trust/border_and_consistency_check.hpp"
#include "trust/border_probe.hpp"
#include "trust/motion_trust.hpp"

using namespace disstab;

namespace {

// A low-contrast texture (a tenth of textured_image's) under sensor
// noise, as the plain background of the large-object-plain profile.
cv::Mat faint(const cv::Mat& texture, double noise_grey, int seed) {
    cv::Mat f32, noise(texture.size(), CV_32F);
    texture.convertTo(f32, CV_32F, 0.1, 0.9 * 128);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_grey);
    f32 += noise;
    cv::Mat out;
    f32.convertTo(out, CV_8U);
    return out;
}

cv::Mat shifted(const cv::Mat& src, cv::Point2d shift) {
    cv::Mat out;
    cv::warpAffine(src, out, cv::Mat(cv::Matx23d(1, 0, shift.x, 0, 1, shift.y)), src.size(),
                   cv::INTER_CUBIC, cv::BORDER_REFLECT);
    return out;
}

}  // namespace

// The ring measures a residual to about a tenth of a pixel on faint, noisy
// texture, checked twice as the estimate check does (the second time from
// the first's answer, near zero shift): it replaces the estimate on nearly
// every frame of a large object over a plain background, so its precision
// is the motion error there. 40 residuals within +-2 px at a tenth of
// textured_image's contrast under 1 grey level of noise: 0.098 px RMS
// (cv::phaseCorrelate, which it used: 0.138).
TEST(BorderProbe, MeasuresAResidualOnFaintTexture) {
    const cv::Mat texture = synth::textured_image(cv::Size(320, 240), 11);
    BorderProbe probe;
    double err2 = 0;
    int seed = 1;
    const int trials = 40;
    for (int trial = 0; trial < trials; ++trial) {
        cv::RNG rng(trial);
        const cv::Point2d truth(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
        const cv::Mat prev = faint(texture, 1.0, seed++);
        const cv::Mat curr = faint(shifted(texture, truth), 1.0, seed++);
        const BorderVerdict v = probe.check(prev, curr, {});
        ASSERT_TRUE(v.has_say) << truth;
        RigidTransform r = v.residual;
        const BorderVerdict again = probe.check(prev, curr, r);
        ASSERT_TRUE(again.has_say) << truth;
        r = compose(again.residual, r);
        err2 += std::pow(r.dx_px - truth.x, 2) + std::pow(r.dy_px - truth.y, 2);
    }
    const double rms = std::sqrt(err2 / trials);
    std::printf("ring residual, faint texture: %.3f px RMS\n", rms);
    EXPECT_LE(rms, 0.12);
}

// Motion blur: the extreme-shake scene of issue 12 (12-20 px per frame at
// 640x480, a half-frame shutter, rendered as the mean of the poses during
// the exposure), analysed at 320x240, each pair's motion from block
// matching (an MSE method, as the clean-frame registration of bench/compare
// agrees). There is no moving object: a residual of 0.6 px or more, which
// would replace the estimate, is the blurs' mismatch. The ring at its
// low-pass for the frames' motion sees one in 2 of 29 pairs, at the fixed
// low-pass in 8.
TEST(BorderProbe, MotionBlurIsNoResidual) {
    test::HardScene scene = test::extreme_shake_with_blur();
    scene.shake.jitter_px = 11.0;  // the extreme-shake profile's, at 640 wide
    scene.frames = 30;
    std::vector<RigidTransform> poses;
    const std::vector<cv::Mat> frames = test::render_hard_scene(scene, cv::Size(640, 480), poses);
    BlockMatchingEstimator block{BlockMatchingOptions{}};
    BorderProbe probe;
    const double override_px = BorderProbeOptions{}.override_px;
    cv::Mat prev, curr;
    int pairs = 0, replaced = 0, replaced_fixed = 0;
    double last_step = 0;
    for (const cv::Mat& f : frames) {
        cv::resize(f, curr, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
        if (!prev.empty()) {
            const MotionEstimate e = block.estimate(prev, curr);
            if (e.ok) {
                const double step = corner_distance_px(e.motion, {}, curr.size());
                const BorderVerdict v =
                    probe.check(prev, curr, e.motion, std::max(step, last_step));
                const BorderVerdict fixed = probe.check(prev, curr, e.motion, 0.0);
                replaced += v.has_say && v.residual_px >= override_px;
                replaced_fixed += fixed.has_say && fixed.residual_px >= override_px;
                last_step = step;
                ++pairs;
            }
        }
        cv::swap(prev, curr);
    }
    std::printf("extreme shake: the ring replaces %d of %d estimates (%d at the fixed low-pass)\n",
                replaced, pairs, replaced_fixed);
    EXPECT_GE(pairs, 25);
    EXPECT_LE(replaced, 2);
    EXPECT_GT(replaced_fixed, 2 * replaced + 2);
}

// The check's low-pass for motion blur follows from the estimate: a wrong
// estimate of a large motion asks for a blur the frames do not have. A
// smooth texture (as the marble floor where
// ../shared/clips/drone_chase_indoor.mp4 has method=anisotropy's estimates
// 10-25 px off on some frames), sharp frames 0.7 px apart, an estimate
// 6.7 px and a degree off: at the low-pass for the estimate's motion the
// ring's patches disagree and it has no say; asked again as for a small
// motion it corrects the estimate.
TEST(BorderAndConsistencyCheck, CorrectsAWrongLargeEstimateOfSharpFrames) {
    const cv::Size analysis(320, 240), full(640, 480);
    cv::Mat texture = synth::textured_image(analysis + cv::Size(64, 64), 5), smooth;
    cv::GaussianBlur(texture, smooth, cv::Size(), 2.5);  // sigma in px
    const RigidTransform truth{0.6, -0.4, 0.002};
    cv::Mat warped;
    cv::warpAffine(smooth, warped, cv::Mat(to_matrix(truth, frame_centre(smooth.size()))),
                   smooth.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    const cv::Rect inside({32, 32}, analysis);
    const cv::Mat prev = smooth(inside).clone(), curr = warped(inside).clone();
    const RigidTransform wrong{truth.dx_px + 6.0, truth.dy_px - 3.0, truth.angle_rad + 0.017};
    const double step = corner_distance_px(wrong, {}, analysis);
    BorderProbe probe;
    const BorderVerdict narrowed = probe.check(prev, curr, wrong, step);
    const BorderVerdict fixed = probe.check(prev, curr, wrong, 0.0);
    std::printf(
        "wrong estimate: the ring at its blur low-pass %s (%d agree), at the fixed %s "
        "(%d)\n",
        narrowed.has_say ? "has a say" : "has no say", narrowed.agreeing,
        fixed.has_say ? "has a say" : "has none", fixed.agreeing);
    EXPECT_FALSE(narrowed.has_say);  // the case this is about
    StabilizerConfig config;
    BorderAndConsistencyCheck check(config);
    MotionEstimate e;
    e.ok = true;
    e.confidence = 0.3;
    e.motion = {wrong.dx_px * 2, wrong.dy_px * 2, wrong.angle_rad};  // full-resolution px
    const MotionEstimate out = check.check(prev, curr, e, full, true);
    const double err = corner_distance_px(
        RigidTransform{out.motion.dx_px / 2, out.motion.dy_px / 2, out.motion.angle_rad}, truth,
        analysis);
    std::printf("checked: %.2f analysis px from the truth at the corners (the estimate: %.1f)\n",
                err, corner_distance_px(wrong, truth, analysis));
    EXPECT_LE(err, 0.4);
}

// The ring's patches are made zero-mean floats in one pass: the same floats
// as convertTo, cv::mean and -=, on random patches of the ring's sizes
// (views into a larger frame, as the ring's are) and odd ones.
TEST(BorderProbe, ZeroMeanFloatIsConvertMeanSubtract) {
    cv::RNG rng(11);
    cv::Mat frame(240, 320, CV_8U), scratch(200, 200, CV_32F);
    for (int trial = 0; trial < 200; ++trial) {
        const int w = trial < 100 ? (trial % 2 ? 159 : 24) : rng.uniform(1, 200);
        const int h = trial < 100 ? (trial % 2 ? 24 : 95) : rng.uniform(1, 200);
        const int lo = rng.uniform(0, 200), hi = rng.uniform(lo + 1, 256);
        rng.fill(frame, cv::RNG::UNIFORM, lo, hi);
        const cv::Mat grey =
            frame(cv::Rect(rng.uniform(0, 320 - w + 1), rng.uniform(0, 240 - h + 1), w, h));
        cv::Mat expected;
        grey.convertTo(expected, CV_32F);
        expected -= cv::mean(expected)[0];
        cv::Mat out = scratch(cv::Rect(0, 0, w, h));
        border_probe_detail::zero_mean_float(grey, out);
        ASSERT_EQ(cv::norm(expected, out, cv::NORM_INF), 0.0) << w << "x" << h;
        ASSERT_EQ(std::memcmp(expected.ptr<float>(h - 1), out.ptr<float>(h - 1), w * sizeof(float)),
                  0);
    }
}

// The ring's unblurred, sharp patches take cv::phaseCorrelate's shift and
// response from the ring's own transforms: whitened_peak_shift() on the
// whitened surface of b * conj(a) gives what cv::phaseCorrelate(a, b)
// gives, on windowed random patches shifted by whole and fractional
// pixels, at the ring's DFT sizes (320x240 analysis frames: 160x24, 24x96;
// 480x270: 240x27, 27x108, odd sides) and others, including peaks by the surface's edges (large
// shifts), where cv::phaseCorrelate's centroid is clipped.
TEST(BorderProbe, WhitenedPeakShiftIsPhaseCorrelate) {
    cv::RNG rng(21);
    int compared = 0, beyond = 0;
    for (const cv::Size size : {cv::Size(160, 24), cv::Size(24, 96), cv::Size(240, 27),
                                cv::Size(27, 108), cv::Size(45, 25), cv::Size(64, 64)}) {
        cv::Mat window;
        cv::createHanningWindow(window, size, CV_32F);
        for (int trial = 0; trial < 40; ++trial) {
            cv::Mat texture(size.height * 2, size.width * 2, CV_32F), a, b;
            rng.fill(texture, cv::RNG::UNIFORM, -50.0, 50.0);
            cv::GaussianBlur(texture, texture, cv::Size(0, 0), rng.uniform(0.5, 1.5));
            const double sx = rng.uniform(-0.45, 0.45) * size.width;
            const double sy = rng.uniform(-0.45, 0.45) * size.height;
            const cv::Matx23d shift(1, 0, size.width / 2.0 - sx, 0, 1, size.height / 2.0 - sy);
            const cv::Matx23d none(1, 0, size.width / 2.0, 0, 1, size.height / 2.0);
            cv::warpAffine(texture, a, none, size, cv::INTER_LINEAR);
            cv::warpAffine(texture, b, shift, size, cv::INTER_LINEAR);
            // A camera's noise: without it the blur leaves frequencies whose
            // whitened phases are float rounding, and cv::phaseCorrelate's
            // packed transforms and cv::dft's complex ones then disagree
            // by up to 0.05 px on the same patches.
            cv::Mat noise(size, CV_32F);
            rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
            a += noise;
            rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
            b += noise;
            double expected_response = 0;
            // (cv::phaseCorrelate multiplies its inputs by the window in place.)
            const cv::Point2d expected =
                cv::phaseCorrelate(a.clone(), b.clone(), window, &expected_response);
            // The whitened surface of b * conj(a), as BorderProbe makes it.
            cv::Mat fa, fb, cross(size, CV_32FC2), raw;
            cv::dft(a.mul(window), fa, cv::DFT_COMPLEX_OUTPUT);
            cv::dft(b.mul(window), fb, cv::DFT_COMPLEX_OUTPUT);
            for (int y = 0; y < size.height; ++y)
                for (int x = 0; x < size.width; ++x) {
                    const cv::Vec2f p = fa.at<cv::Vec2f>(y, x), q = fb.at<cv::Vec2f>(y, x);
                    const float re = q[0] * p[0] + q[1] * p[1], im = q[1] * p[0] - q[0] * p[1];
                    const float mag = std::sqrt(re * re + im * im);
                    cross.at<cv::Vec2f>(y, x) =
                        mag > 0 ? cv::Vec2f(re / mag, im / mag) : cv::Vec2f(0, 0);
                }
            cv::idft(cross, raw, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
            double response = 0;
            const cv::Point2d s = border_probe_detail::whitened_peak_shift(raw, response);
            // Float rounding: within 1e-5 px nearly always, 2e-3 px at most
            // (a weak peak, whose 5 x 5 sum is small).
            EXPECT_NEAR(s.x, expected.x, 2e-3) << size << " trial " << trial;
            EXPECT_NEAR(s.y, expected.y, 2e-3) << size << " trial " << trial;
            beyond += std::fabs(s.x - expected.x) > 1e-5;
            beyond += std::fabs(s.y - expected.y) > 1e-5;
            EXPECT_NEAR(response, expected_response, 1e-4) << size << " trial " << trial;
            ++compared;
        }
    }
    EXPECT_EQ(compared, 240);
    EXPECT_LE(beyond, 12);  // of 480 coordinates
}
