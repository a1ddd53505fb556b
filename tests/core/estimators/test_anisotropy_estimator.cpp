// method=anisotropy: what only the deck's anisotropy method does (its
// ground-truth cases and what every method does alike: test_estimators.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "disstab/stabilizer.hpp"
#include "estimator_cases.hpp"
#include "estimators/anisotropy_estimator.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;
using namespace disstab::test;

// The deck's rule alone (median translation, pivot angle) gets the rotation
// but, under rotation, not the translation: the median vector is the motion
// of wherever the median corner is. The robust refinement (ours) is what
// meets the tolerance; this records both.
TEST(Anisotropy, RobustRefinementImprovesOnTheDeckRule) {
    synth::SyntheticScene scene({640, 480}, 21);
    const RigidTransform pose0{2.0, -1.0, rad_from_deg(0.2)};
    const RigidTransform pose1 = compose(RigidTransform{4.0, 3.0, rad_from_deg(-1.5)}, pose0);
    const RigidTransform truth = scaled(synth::motion_between(pose0, pose1), 0.5);
    cv::Mat a, b;
    cv::resize(scene.render(pose0, 0), a, {320, 240}, 0, 0, cv::INTER_AREA);
    cv::resize(scene.render(pose1, 1), b, {320, 240}, 0, 0, cv::INTER_AREA);
    AnisotropyEstimator est({});
    const MotionEstimate e = est.estimate(a, b);
    ASSERT_TRUE(e.ok);
    const RigidTransform deck = est.deck_motion();
    const double deck_px = std::hypot(deck.dx_px - truth.dx_px, deck.dy_px - truth.dy_px);
    const double refined_px =
        std::hypot(e.motion.dx_px - truth.dx_px, e.motion.dy_px - truth.dy_px);
    std::printf(
        "[ errors   ] analysis px: deck rule %.3f px %.4f deg (pivot %d), "
        "refined %.3f px %.4f deg\n",
        deck_px, deg_from_rad(std::abs(deck.angle_rad - truth.angle_rad)), est.last_pivot(),
        refined_px, deg_from_rad(std::abs(e.motion.angle_rad - truth.angle_rad)));
    EXPECT_NEAR(deg_from_rad(deck.angle_rad), deg_from_rad(truth.angle_rad), 0.1);
    EXPECT_GE(est.last_pivot(), 0);
    EXPECT_LT(refined_px, 0.05);
    EXPECT_LT(refined_px, deck_px);
}

// Pure rotation about the frame centre: the pivot the deck's rule picks is
// the centre.
TEST(Anisotropy, PivotOfARotationAboutTheCentreIsTheCentre) {
    synth::SyntheticScene scene({320, 240}, 3);
    AnisotropyEstimator est({});
    const MotionEstimate e =
        est.estimate(scene.render({0, 0, 0}, 0), scene.render({0, 0, rad_from_deg(1.0)}, 1));
    ASSERT_TRUE(e.ok);
    EXPECT_EQ(est.last_pivot(), 0);
    EXPECT_NEAR(deg_from_rad(est.deck_motion().angle_rad), 1.0, 0.05);
    EXPECT_NEAR(deg_from_rad(e.motion.angle_rad), 1.0, 0.02);
}

// The per-frame normalisation: a change of exposure and contrast between the
// frames does not move the estimate.
TEST(Anisotropy, BrightnessAndContrastChangesDoNotMatter) {
    synth::SyntheticScene scene({320, 240}, 6);
    const RigidTransform pose1{2.5, -1.5, rad_from_deg(0.6)};
    const cv::Mat a = scene.render({0, 0, 0}, 0), b = scene.render(pose1, 1);
    cv::Mat darker;
    b.convertTo(darker, CV_8U, 0.7, 20.0);
    AnisotropyEstimator est({});
    const MotionEstimate same = est.estimate(a, b), changed = est.estimate(a, darker);
    ASSERT_TRUE(same.ok && changed.ok);
    EXPECT_NEAR(changed.motion.dx_px, pose1.dx_px, 0.05);
    EXPECT_NEAR(changed.motion.dy_px, pose1.dy_px, 0.05);
    EXPECT_NEAR(deg_from_rad(changed.motion.angle_rad), 0.6, 0.02);
    EXPECT_NEAR(changed.motion.dx_px, same.motion.dx_px, 0.03);
    EXPECT_NEAR(changed.motion.dy_px, same.motion.dy_px, 0.03);
    EXPECT_GT(changed.confidence, 0.8);
}

// Cornerness needs both: a straight edge (strong, one direction) and a
// smooth ramp (no energy) give no corners; the corners of a square do.
TEST(Anisotropy, EdgesAreNotCorners) {
    cv::Mat edge(240, 320, CV_8UC1, cv::Scalar(60));
    edge(cv::Rect(160, 0, 160, 240)).setTo(200);
    cv::GaussianBlur(edge, edge, cv::Size(0, 0), 1.0);
    AnisotropyEstimator est({});
    EXPECT_FALSE(est.estimate(edge, edge).ok);
    EXPECT_TRUE(est.corners().empty());

    cv::Mat square(240, 320, CV_8UC1, cv::Scalar(60));
    square(cv::Rect(100, 80, 120, 80)).setTo(200);
    cv::GaussianBlur(square, square, cv::Size(0, 0), 1.0);
    est.estimate(square, square);
    const auto& c = est.corners();
    ASSERT_EQ(c.size(), 4u);
    for (const cv::Point2d t : {cv::Point2d(99.5, 79.5), cv::Point2d(219.5, 79.5),
                                cv::Point2d(99.5, 159.5), cv::Point2d(219.5, 159.5)}) {
        double nearest = 1e9;
        for (const cv::Point& p : c) nearest = std::min(nearest, std::hypot(p.x - t.x, p.y - t.y));
        // Box windows: the measure peaks where the 15x15 window holds both
        // edges of the corner, about half a window inside it; the patch
        // matched there (the same 15x15) still holds the corner.
        EXPECT_LT(nearest, 0.5 * std::sqrt(2.0) * 15) << t;
    }
}

// Sensor noise of a grey level on a flat frame is not stretched into
// texture by the normalisation.
TEST(Anisotropy, NoiseOfAGreyLevelIsNotTexture) {
    AnisotropyEstimator est({});
    cv::Mat a(240, 320, CV_8UC1), b(240, 320, CV_8UC1);
    cv::RNG rng(2);
    rng.fill(a, cv::RNG::NORMAL, 128, 1.0);
    rng.fill(b, cv::RNG::NORMAL, 128, 1.0);
    EXPECT_FALSE(est.estimate(a, b).ok);
}

TEST(Anisotropy, CornersAreSpreadAndBounded) {
    const cv::Mat f = synth::textured_image({320, 240}, 9);
    AnisotropyOptions o;
    AnisotropyEstimator est(o);
    est.estimate(f, f);
    const auto& c = est.corners();
    EXPECT_GT(int(c.size()), o.max_corners / 2);
    EXPECT_LE(int(c.size()), o.max_corners);
    expect_corners_apart(c, o.min_distance_px);
}

// The deck's search window: +-20 analysis pixels are reached; a motion
// well beyond, where no corner is in reach of the first search, is not (a
// little beyond, 26 px, the corners matched at the window's edge move the
// second search, which finds it: SearchMovedByTheMedianAfterALargeMotion).
TEST(Anisotropy, SearchWindowIsTheDecks41x41) {
    synth::SyntheticScene scene({320, 240}, 14);
    AnisotropyEstimator est({});
    const cv::Mat a = scene.render({0, 0, 0}, 0);
    const MotionEstimate near = est.estimate(a, scene.render({17.0, -12.0, 0.0}, 1));
    ASSERT_TRUE(near.ok);
    EXPECT_NEAR(near.motion.dx_px, 17.0, 0.05);
    EXPECT_NEAR(near.motion.dy_px, -12.0, 0.05);
    const MotionEstimate far = est.estimate(a, scene.render({35.0, 0.0, 0.0}, 1));
    EXPECT_TRUE(!far.ok || std::abs(far.motion.dx_px - 35.0) > 1.0);
}

// A motion of half the radius and more: the corners that moved beyond the
// radius are out of the first search's reach (extreme shake at 10 fps,
// bench/compare extreme-shake seed 3 frame 37: 22 analysis px, 45 of 200
// corners matched), and both searches are done again moved by the median
// of what matched. Here a 21 px motion with a rotation that carries the
// corners on the far side past 20 px.
TEST(Anisotropy, SearchMovedByTheMedianAfterALargeMotion) {
    synth::SyntheticScene scene({320, 240}, 14);
    for (const RigidTransform& pose1 : {RigidTransform{6.0, 20.0, rad_from_deg(2.5)},
                                        RigidTransform{-19.0, -8.0, rad_from_deg(-2.5)}}) {
        const RigidTransform pose0{0, 0, 0};
        const RigidTransform truth = synth::motion_between(pose0, pose1);
        AnisotropyEstimator est({});
        const MotionEstimate e = est.estimate(scene.render(pose0, 0), scene.render(pose1, 1));
        ASSERT_TRUE(e.ok);
        print_errors(e, truth);
        expect_motion_near(e, truth, 0.1, 0.05);
        EXPECT_GT(e.confidence, 0.7);
    }
}
