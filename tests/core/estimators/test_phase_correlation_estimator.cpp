// method=phase: what only phase correlation does (its ground-truth cases
// and what every method does alike: test_estimators.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "../hard_scene_frames.hpp"
#include "disstab/stabilizer.hpp"
#include "estimator_cases.hpp"
#include "estimators/phase_correlation_estimator.hpp"
#include "synthetic/synthetic_scene.hpp"
#include "trust/motion_trust.hpp"

using namespace disstab;
using namespace disstab::test;

namespace {

StabilizerConfig phase_config() {
    return estimation_only(MethodKind::Phase);
}

void expect_same(const MotionEstimate& a, const MotionEstimate& b) {
    EXPECT_EQ(a.ok, b.ok);
    EXPECT_EQ(a.motion.dx_px, b.motion.dx_px);
    EXPECT_EQ(a.motion.dy_px, b.motion.dy_px);
    EXPECT_EQ(a.motion.angle_rad, b.motion.angle_rad);
    EXPECT_EQ(a.confidence, b.confidence);
    EXPECT_EQ(a.support, b.support);
}

cv::Mat analysis_frame(const synth::SyntheticScene& scene, const RigidTransform& pose, int index) {
    cv::Mat small;
    cv::resize(scene.render(pose, index), small, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    return small;
}

}  // namespace

// The whole-frame peak alone, the fallback when too few tiles agree (here:
// more are asked for than there are), and motion-model=translation: a
// translation, angle exactly 0.
TEST(PhaseCorrelation, GlobalPeakAndTranslationModel) {
    StabilizerConfig global_peak = phase_config(), translation = phase_config();
    global_peak.phase.min_tiles = global_peak.phase.tiles_x * global_peak.phase.tiles_y + 1;
    translation.motion_model = MotionModel::Translation;
    const synth::SyntheticScene scene = scene_with(false);
    for (const StabilizerConfig& config : {global_peak, translation})
        for (const RigidTransform& motion :
             {RigidTransform{3.0, -2.0, 0.0}, RigidTransform{-7.5, 4.25, 0.0},
              RigidTransform{12.3, 0.6, 0.0}}) {
            const MotionEstimate e = estimate_pair(scene, {}, motion, config);
            ASSERT_TRUE(e.ok);
            EXPECT_NEAR(e.motion.dx_px, motion.dx_px, 0.15);
            EXPECT_NEAR(e.motion.dy_px, motion.dy_px, 0.15);
            EXPECT_EQ(e.motion.angle_rad, 0.0);
            EXPECT_GT(e.confidence, 0.8);
        }
}

// Flat after textured, and textured after flat (the spectra of the
// previous frame are kept between calls).
TEST(PhaseCorrelation, FlatNextToTexturedGivesNoEstimate) {
    PhaseCorrelationEstimator est({});
    const cv::Mat textured = synth::textured_image({320, 240}, 5);
    const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(40));
    EXPECT_FALSE(est.estimate(textured, flat).ok);
    EXPECT_FALSE(est.estimate(flat, textured).ok);
}

// The previous frame's spectra are reused only when the previous frame is
// the last current one, content and all: unrelated pairs, buffers reused in
// place (as the Stabilizer does) and reset() all give what a fresh estimator
// gives.
TEST(PhaseCorrelation, CacheNeverChangesTheResult) {
    synth::SyntheticScene scene({640, 480}, 33);
    scene.add_object({cv::Rect2d(80, 60, 120, 100), cv::Point2d(4, -3), 12});
    const cv::Mat f0 = analysis_frame(scene, {0, 0, 0}, 0);
    const cv::Mat f1 = analysis_frame(scene, {3.5, -2.0, 0.004}, 1);
    const cv::Mat f2 = analysis_frame(scene, {1.0, 2.5, -0.006}, 2);
    const cv::Mat f3 = analysis_frame(scene, {-4.0, 0.5, 0.01}, 3);
    auto fresh = [](const cv::Mat& a, const cv::Mat& b) {
        PhaseCorrelationEstimator e({});
        return e.estimate(a, b);
    };

    PhaseCorrelationEstimator est({});
    expect_same(est.estimate(f0, f1), fresh(f0, f1));
    expect_same(est.estimate(f1, f2), fresh(f1, f2));  // the cached case
    expect_same(est.estimate(f0, f3), fresh(f0, f3));  // unrelated to the last pair
    // Same buffer, new content: the Stabilizer swaps and refills its buffers.
    cv::Mat buffer = f1.clone();
    expect_same(est.estimate(f0, buffer), fresh(f0, f1));
    f2.copyTo(buffer);
    expect_same(est.estimate(buffer, f3), fresh(f2, f3));
    // One pixel changed is a different frame.
    cv::Mat nudged = f3.clone();
    nudged.at<uchar>(120, 160) ^= 0x40;
    expect_same(est.estimate(nudged, f0), fresh(nudged, f0));
    est.reset();
    expect_same(est.estimate(f0, f0), fresh(f0, f0));
    // A size change re-lays the windows.
    cv::Mat half0, half1;
    cv::resize(f0, half0, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    cv::resize(f1, half1, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    expect_same(est.estimate(half0, half1), fresh(half0, half1));
}

TEST(PhaseCorrelation, DoesNotModifyItsInputs) {
    const cv::Mat a = synth::textured_image({320, 240}, 5),
                  b = synth::textured_image({320, 240}, 6);
    const cv::Mat a0 = a.clone(), b0 = b.clone();
    PhaseCorrelationEstimator est({});
    est.estimate(a, b);
    EXPECT_EQ(cv::norm(a, a0, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(b, b0, cv::NORM_INF), 0.0);
}

namespace {

// Phase alone on issue 12's extreme shake (13 px/frame at 480 wide: 8-18
// analysis px between frames, a half-frame shutter), against the truth of
// what a registration of blurred frames can find: each frame is the mean of
// the poses over its exposure (tests/core/hard_scene_frames.hpp), and at
// the low frequencies a blur kernel's phase is its centroid's shift, so the
// frames are registered at their exposures' mean poses, three quarters of
// the way from the previous pose to their own. Full-resolution px RMS.
double blurred_shake_rms_px(const PhaseCorrelationOptions& options) {
    test::HardScene scene = test::extreme_shake_with_blur();
    scene.frames = 30;
    std::vector<RigidTransform> poses;
    const std::vector<cv::Mat> frames = test::render_hard_scene(scene, cv::Size(640, 480), poses);
    const auto exposure_mean = [&](int i) {
        if (i == 0) return poses[0];
        const double f = 1.0 - 0.5 * scene.shutter;
        return RigidTransform{
            poses[i - 1].dx_px + f * (poses[i].dx_px - poses[i - 1].dx_px),
            poses[i - 1].dy_px + f * (poses[i].dy_px - poses[i - 1].dy_px),
            poses[i - 1].angle_rad + f * (poses[i].angle_rad - poses[i - 1].angle_rad)};
    };
    PhaseCorrelationEstimator est(options);
    cv::Mat prev, curr;
    double err2 = 0;
    int pairs = 0;
    for (int i = 0; i < int(frames.size()); ++i) {
        cv::resize(frames[i], curr, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
        // From the second blurred frame on: frame 0 has no blur.
        if (i > 1) {
            const MotionEstimate e = est.estimate(prev, curr);
            const RigidTransform truth =
                synth::motion_between(exposure_mean(i - 1), exposure_mean(i));
            const RigidTransform got{2 * e.motion.dx_px, 2 * e.motion.dy_px, e.motion.angle_rad};
            err2 += std::pow(corner_distance_px(got, truth, cv::Size(640, 480)), 2);
            ++pairs;
        }
        cv::swap(prev, curr);
    }
    return std::sqrt(err2 / std::max(1, pairs));
}

}  // namespace

// Motion blur (issue 12): after a large motion the second pass low-passes
// the spectrum below the frequencies the two frames' different smears
// scramble. Without it (blur_lowpass_px_cycles 0) phase is 1.93 px RMS (at
// the corners, 28 pairs) from the truth of blurred frames, with it 0.86.
TEST(PhaseCorrelation, MotionBlurLowPassFollowsTheExposures) {
    PhaseCorrelationOptions none;
    none.blur_lowpass_px_cycles = 0.0;
    const double with = blurred_shake_rms_px({}), without = blurred_shake_rms_px(none);
    std::printf(
        "extreme shake, blurred: %.3f px RMS at the corners (%.3f without the blur "
        "low-pass)\n",
        with, without);
    EXPECT_LT(with, 1.0);
    EXPECT_LT(with, 0.6 * without);
}

// A shift the tiles cannot hold: their peaks fall under min_tile_response
// once the shift takes a good part of a tile (extreme shake at 10 fps,
// bench/compare extreme-shake seed 3 frame 37: 22 analysis px down 60 px
// tiles, with motion blur). Here tiles of 32 px and a sharp pair make the
// same case: the whole frame still has its peak, and the tiles, fitted
// again with its translation undone, give the rotation and a confidence.
// Before, the translation alone came out, angle 0 at confidence 0 (no tile
// agreed with it), and the frame was held.
TEST(PhaseCorrelation, TilesRecentredOnTheGlobalPeakAfterALargeShift) {
    synth::SyntheticScene scene({320, 240}, 14);
    PhaseCorrelationOptions small_tiles;
    small_tiles.max_tile_px = 32;
    for (const RigidTransform& pose1 : {RigidTransform{4.0, 18.0, rad_from_deg(1.0)},
                                        RigidTransform{-20.0, 5.0, rad_from_deg(-1.0)}}) {
        const RigidTransform pose0{0, 0, 0};
        const RigidTransform truth = synth::motion_between(pose0, pose1);
        PhaseCorrelationEstimator est(small_tiles);
        const MotionEstimate e = est.estimate(scene.render(pose0, 0), scene.render(pose1, 1));
        ASSERT_TRUE(e.ok);
        print_errors(e, truth);
        expect_motion_near(e, truth, 0.1, 0.1);
        EXPECT_GT(e.confidence, 0.8);
    }
}
