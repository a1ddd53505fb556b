// What the estimator ground-truth tests share: the synthetic cases, running
// a frame pair or a shaky sequence through the Stabilizer, and the checks
// every method must pass the same way. Tolerances stay with each method's
// test.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/motion_estimator.hpp"
#include "disstab/stabilizer.hpp"
#include "synthetic/synthetic_scene.hpp"

namespace disstab::test {

/// A camera motion between the two frames of a case, with or without the
/// moving object of scene_with().
struct Case {
    RigidTransform motion;
    bool with_object;
};

/// Translations only, no object.
inline std::vector<Case> translation_cases() {
    return {Case{{3.0, -2.0, 0.0}, false}, Case{{-7.5, 4.25, 0.0}, false},
            Case{{12.3, 0.6, 0.0}, false}};
}

/// A rotation about the frame centre, and one with a translation; no object.
inline std::vector<Case> rotation_cases() {
    return {Case{{0.0, 0.0, rad_from_deg(0.8)}, false},
            Case{{4.0, 3.0, rad_from_deg(-1.5)}, false}};
}

/// A rotation with a translation the other way (not in every method's list).
inline Case opposite_rotation_case() {
    return Case{{-5.5, 2.5, rad_from_deg(1.0)}, false};
}

/// The camera moving while the object of scene_with(true) moves against it.
inline std::vector<Case> moving_object_cases() {
    return {Case{{3.0, -2.0, 0.0}, true},
            // The object moves only ~2 px away from the background here.
            Case{{-6.0, 4.0, rad_from_deg(0.7)}, true}, Case{{8.0, 1.5, rad_from_deg(-1.2)}, true}};
}

/// The lists one after the other, for ::testing::ValuesIn.
inline std::vector<Case> concat(std::initializer_list<std::vector<Case>> lists) {
    std::vector<Case> all;
    for (const auto& l : lists) all.insert(all.end(), l.begin(), l.end());
    return all;
}

/// `method` alone: no smoothing, so a result's estimate is the method's.
inline StabilizerConfig estimation_only(MethodKind method) {
    StabilizerConfig c;
    c.method = method;
    c.smoother = SmootherKind::None;
    return c;
}

/// The 640x480 scene of the cases; with `object`, 20% of the frame moving
/// against the camera.
inline synth::SyntheticScene scene_with(bool object) {
    synth::SyntheticScene scene({640, 480}, 21);
    if (object) scene.add_object({cv::Rect2d(300, 150, 256, 240), cv::Point2d(-9, 6), 77});
    return scene;
}

/// The motion between two rendered frames, through the Stabilizer, so that
/// the analysis scaling (0.5) and the conversion back to full-resolution
/// pixels are part of what is tested.
inline MotionEstimate estimate_pair(const synth::SyntheticScene& scene, const RigidTransform& pose0,
                                    const RigidTransform& pose1, const StabilizerConfig& config) {
    Stabilizer stab(config);
    stab.push(scene.render(pose0, 0), LumaSource::Grey);
    stab.pop();
    stab.push(scene.render(pose1, 1), LumaSource::Grey);
    auto r = stab.pop();
    EXPECT_TRUE(r.has_value());
    return r ? r->estimate : MotionEstimate{};
}

struct CaseResult {
    RigidTransform truth;
    MotionEstimate estimate;
};

/// A case estimated from the pose {2, -1, 0.2 deg} of scene_with(), after
/// asserting the object's coverage: call through ASSERT_NO_FATAL_FAILURE.
inline void run_case(const Case& tc, const StabilizerConfig& config, CaseResult& out) {
    const synth::SyntheticScene scene = scene_with(tc.with_object);
    if (tc.with_object) {
        ASSERT_NEAR(scene.object_coverage(0), 0.20, 0.01);
    }
    const RigidTransform pose0{2.0, -1.0, rad_from_deg(0.2)};
    const RigidTransform pose1 = compose(tc.motion, pose0);
    out.truth = synth::motion_between(pose0, pose1);
    out.estimate = estimate_pair(scene, pose0, pose1, config);
}

/// The errors of a case's estimate, on stdout beside the test's result.
inline void print_errors(const MotionEstimate& e, const RigidTransform& truth) {
    std::printf("[ errors   ] dx %+.3f dy %+.3f px, angle %+.4f deg, confidence %.2f, support %d\n",
                e.motion.dx_px - truth.dx_px, e.motion.dy_px - truth.dy_px,
                deg_from_rad(e.motion.angle_rad - truth.angle_rad), e.confidence, e.support);
}

inline bool finite(const RigidTransform& t) {
    return std::isfinite(t.dx_px) && std::isfinite(t.dy_px) && std::isfinite(t.angle_rad);
}

/// Uniform flat frames (black, grey, white) give no estimate at all.
inline void expect_flat_frames_give_no_estimate(MotionEstimator& est) {
    for (int grey : {0, 128, 255}) {
        const cv::Mat f(240, 320, CV_8UC1, cv::Scalar(grey));
        const MotionEstimate e = est.estimate(f, f);
        EXPECT_FALSE(e.ok);
        EXPECT_EQ(e.confidence, 0.0);
        EXPECT_TRUE(e.motion.is_identity());
    }
}

/// The estimate between two unrelated frames of uniform noise (320x240).
inline MotionEstimate estimate_noise(MotionEstimator& est) {
    cv::Mat a(240, 320, CV_8UC1), b(240, 320, CV_8UC1);
    cv::RNG rng(1);
    rng.fill(a, cv::RNG::UNIFORM, 0, 256);
    rng.fill(b, cv::RNG::UNIFORM, 0, 256);
    return est.estimate(a, b);
}

/// The frame pair of the determinism tests: 320x240, an object, a small
/// translation and rotation.
inline std::pair<cv::Mat, cv::Mat> determinism_pair() {
    synth::SyntheticScene scene({320, 240}, 8);
    scene.add_object({cv::Rect2d(100, 60, 100, 90), cv::Point2d(5, 3), 4});
    return {scene.render({0, 0, 0}, 0), scene.render({2.5, -1, 0.01}, 1)};
}

/// The estimated motion within tolerance_px of the truth in x and y and
/// tolerance_deg in angle.
inline void expect_motion_near(const MotionEstimate& e, const RigidTransform& truth,
                               double tolerance_px, double tolerance_deg) {
    EXPECT_NEAR(e.motion.dx_px, truth.dx_px, tolerance_px);
    EXPECT_NEAR(e.motion.dy_px, truth.dy_px, tolerance_px);
    EXPECT_NEAR(deg_from_rad(e.motion.angle_rad), deg_from_rad(truth.angle_rad), tolerance_deg);
}

/// The same motion to the bit.
inline void expect_same_motion(const MotionEstimate& a, const MotionEstimate& b) {
    EXPECT_EQ(a.motion.dx_px, b.motion.dx_px);
    EXPECT_EQ(a.motion.dy_px, b.motion.dy_px);
    EXPECT_EQ(a.motion.angle_rad, b.motion.angle_rad);
}

/// No two of `corners` closer than min_distance_px (the corner trackers'
/// thinning).
inline void expect_corners_apart(const std::vector<cv::Point>& corners, int min_distance_px) {
    for (std::size_t i = 0; i < corners.size(); ++i)
        for (std::size_t j = i + 1; j < corners.size(); ++j)
            EXPECT_GE(std::hypot(corners[i].x - corners[j].x, corners[i].y - corners[j].y),
                      min_distance_px);
}

/// The two objects of the shaky sequences.
inline std::vector<synth::MovingObject> two_objects() {
    return {{cv::Rect2d(30, 40, 160, 130), cv::Point2d(5, 2), 5},
            {cv::Rect2d(280, 200, 150, 120), cv::Point2d(-4, -3), 6}};
}

struct SequenceError {
    double rms_px = 0;   ///< translation
    double rms_deg = 0;  ///< rotation
};

/// Every frame pair of a shaky 16-frame sequence of a 480x360 scene with
/// `objects`, estimated through the Stabilizer: the RMS error against the
/// true motion. With expect_every_estimate_ok, a pair without an estimate
/// is a failure.
inline SequenceError shaky_sequence_error(const StabilizerConfig& config,
                                          const std::vector<synth::MovingObject>& objects,
                                          bool expect_every_estimate_ok) {
    synth::SyntheticScene scene({480, 360}, 31);
    for (const auto& o : objects) scene.add_object(o);
    synth::ShakeProfile profile;
    profile.jitter_px = 4.0;
    profile.jitter_deg = 0.6;
    profile.seed = 3;
    const int n = 16;
    const auto poses = synth::camera_path(profile, n);
    Stabilizer stab(config);
    double sq_px = 0, sq_deg = 0;
    for (int i = 0; i < n; ++i) {
        stab.push(scene.render(poses[i], i), LumaSource::Grey);
        const FrameResult r = *stab.pop();
        if (i == 0) continue;
        if (expect_every_estimate_ok) {
            EXPECT_TRUE(r.estimate.ok) << "frame " << i;
        }
        const RigidTransform truth = synth::motion_between(poses[i - 1], poses[i]);
        sq_px += std::pow(r.estimate.motion.dx_px - truth.dx_px, 2) +
                 std::pow(r.estimate.motion.dy_px - truth.dy_px, 2);
        sq_deg += std::pow(deg_from_rad(r.estimate.motion.angle_rad - truth.angle_rad), 2);
    }
    return {std::sqrt(sq_px / (n - 1)), std::sqrt(sq_deg / (n - 1))};
}

}  // namespace disstab::test
