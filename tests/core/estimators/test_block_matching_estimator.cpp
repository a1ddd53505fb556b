// method=block: what only block matching does (its ground-truth cases and
// what every method does alike: test_estimators.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "../hard_scene_frames.hpp"
#include "disstab/stabilizer.hpp"
#include "estimator_cases.hpp"
#include "estimators/block_matching_estimator.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;
using namespace disstab::test;

namespace {

StabilizerConfig block_config() {
    return estimation_only(MethodKind::Block);
}

}  // namespace

// motion-model=translation: the shift of the rigid fit alone, angle exactly 0.
TEST(BlockMatching, TranslationModelGivesTheShiftAlone) {
    StabilizerConfig config = block_config();
    config.motion_model = MotionModel::Translation;
    for (bool object : {false, true}) {
        const synth::SyntheticScene scene = scene_with(object);
        const RigidTransform pose0{2.0, -1.0, 0.0}, pose1{-5.5, 3.25, 0.0};
        const RigidTransform truth = synth::motion_between(pose0, pose1);
        const MotionEstimate e = estimate_pair(scene, pose0, pose1, config);
        ASSERT_TRUE(e.ok);
        EXPECT_NEAR(e.motion.dx_px, truth.dx_px, 0.2);
        EXPECT_NEAR(e.motion.dy_px, truth.dy_px, 0.2);
        EXPECT_EQ(e.motion.angle_rad, 0.0);
    }
}

// The coarse-to-fine search must find what the exhaustive one finds.
TEST(BlockMatching, CoarseToFineMatchesExhaustiveSearch) {
    const synth::SyntheticScene scene = scene_with(true);
    const RigidTransform pose0{0, 0, 0}, pose1{-9.0, 13.5, rad_from_deg(0.6)};
    StabilizerConfig fast = block_config(), full = block_config();
    full.block.coarse_to_fine = false;
    const MotionEstimate a = estimate_pair(scene, pose0, pose1, fast);
    const MotionEstimate b = estimate_pair(scene, pose0, pose1, full);
    ASSERT_TRUE(a.ok && b.ok);
    EXPECT_NEAR(a.motion.dx_px, b.motion.dx_px, 0.02);
    EXPECT_NEAR(a.motion.dy_px, b.motion.dy_px, 0.02);
    EXPECT_NEAR(a.motion.angle_rad, b.motion.angle_rad, rad_from_deg(0.005));
    EXPECT_NEAR(a.support, b.support, 3);
}

// Extreme shake (issue 12): 40-50 px at full resolution is 20-25 analysis
// px, beyond the +-15 of the first search. Most blocks' minima land on its
// edge, and the frame is searched again over twice the range: the motion is
// found as precisely as within the range, also with a rotation and with a
// moving object.
TEST(BlockMatching, MotionBeyondTheRangeIsFoundByTheWideSearch) {
    for (bool object : {false, true}) {
        const synth::SyntheticScene scene = scene_with(object);
        for (const RigidTransform& pose1 :
             {RigidTransform{40.0, 0.0, 0.0}, RigidTransform{0.0, -44.0, 0.0},
              RigidTransform{-36.5, 34.25, 0.0}, RigidTransform{47.0, 13.5, rad_from_deg(0.8)},
              RigidTransform{-21.0, -49.5, rad_from_deg(-0.6)}}) {
            const RigidTransform truth = synth::motion_between({}, pose1);
            const MotionEstimate e = estimate_pair(scene, {}, pose1, block_config());
            ASSERT_TRUE(e.ok) << pose1.dx_px << "," << pose1.dy_px << " object " << object;
            EXPECT_GT(e.confidence, 0.3);
            EXPECT_NEAR(e.motion.dx_px, truth.dx_px, 0.25) << pose1.dx_px << "," << pose1.dy_px;
            EXPECT_NEAR(e.motion.dy_px, truth.dy_px, 0.25) << pose1.dx_px << "," << pose1.dy_px;
            EXPECT_NEAR(e.motion.angle_rad, truth.angle_rad, rad_from_deg(0.05));
        }
    }
}

// Without the wide search (wide_search_beyond_share=0) the same 40 px are
// beyond the range: the minima on its edge are dropped, so there is no
// confident (wrong) answer.
TEST(BlockMatching, MotionBeyondTheSearchRangeIsNotTrusted) {
    const synth::SyntheticScene scene = scene_with(false);
    StabilizerConfig narrow = block_config();
    narrow.block.wide_search_beyond_share = 0;
    for (const RigidTransform& motion :
         {RigidTransform{40.0, 0.0, 0.0}, RigidTransform{0.0, -40.0, 0.0},
          RigidTransform{36.0, 34.0, 0.0}}) {
        const MotionEstimate e = estimate_pair(scene, {}, motion, narrow);
        EXPECT_TRUE(finite(e.motion));
        EXPECT_TRUE(!e.ok || e.confidence < 0.3) << motion.dx_px << "," << motion.dy_px;
    }
    // Beyond the wide range as well (+-30 analysis px): the same.
    for (const RigidTransform& motion :
         {RigidTransform{70.0, 0.0, 0.0}, RigidTransform{0.0, -68.0, 0.0},
          RigidTransform{66.0, 64.0, 0.0}}) {
        const MotionEstimate e = estimate_pair(scene, {}, motion, block_config());
        EXPECT_TRUE(finite(e.motion));
        EXPECT_TRUE(!e.ok || e.confidence < 0.3) << motion.dx_px << "," << motion.dy_px;
    }
}

// One straight edge: every block on it matches anywhere along it (the
// aperture problem), which must not pass for a motion.
TEST(BlockMatching, AnEdgeAloneGivesNoEstimate) {
    cv::Mat a(240, 320, CV_8UC1, cv::Scalar(60));
    a(cv::Rect(0, 0, 150, 240)).setTo(190);
    cv::GaussianBlur(a, a, cv::Size(0, 0), 1.0);
    cv::Mat b;
    cv::warpAffine(a, b, cv::Mat(cv::Matx23d(1, 0, 3, 0, 1, 0)), a.size(), cv::INTER_LINEAR,
                   cv::BORDER_REPLICATE);
    BlockMatchingEstimator est({});
    const MotionEstimate e = est.estimate(a, b);
    EXPECT_FALSE(e.ok);
    EXPECT_EQ(e.confidence, 0.0);
}

TEST(BlockMatching, FramesSmallerThanABlockAndItsRangeGiveNoEstimate) {
    BlockMatchingEstimator est({});
    for (cv::Size size : {cv::Size(12, 10), cv::Size(45, 200), cv::Size(200, 45)}) {
        const cv::Mat f = synth::textured_image(size, 5);
        EXPECT_FALSE(est.estimate(f, f).ok);
    }
}

// The number of blocks is bounded whatever the frame size (that is what
// keeps 960x540 analysis as cheap as 320x240).
TEST(BlockMatching, BlockCountIsBounded) {
    for (cv::Size size : {cv::Size(320, 240), cv::Size(960, 540), cv::Size(1920, 1080)}) {
        const cv::Mat f = synth::textured_image(size, 9);
        BlockMatchingOptions options;
        BlockMatchingEstimator est(options);
        const MotionEstimate e = est.estimate(f, f);
        ASSERT_TRUE(e.ok);
        EXPECT_LE(e.support, options.max_blocks);
        EXPECT_GE(e.support, options.max_blocks / 2) << size;
    }
}

namespace {

// The weak-texture scene of issue 12 through block matching.
WeakTextureRun weak_texture_run(double contrast, double noise_grey) {
    BlockMatchingEstimator est{BlockMatchingOptions{}};
    return test::weak_texture_run(est, contrast, noise_grey);
}

}  // namespace

// Contrast 0.15 under 2 grey levels of noise: the fixed gates let a
// handful of blocks through (5 of 39 pairs estimated, 3.8 px RMS); gated
// against the frame's noise every pair is, to 0.07 px when written.
TEST(BlockMatching, WeakTextureIsMatchedAgainstItsNoise) {
    const WeakTextureRun r = weak_texture_run(0.15, 2.0);
    EXPECT_EQ(r.estimated, 24);
    EXPECT_LT(r.rms_px, 0.15);
}

// A plain frame under noise gives no estimate.
TEST(BlockMatching, NoiseAloneIsNotTexture) {
    for (double noise : {2.0, 8.0}) EXPECT_EQ(weak_texture_run(0.0, noise).estimated, 0) << noise;
}
