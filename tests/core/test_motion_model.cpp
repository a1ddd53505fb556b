// motion-model: translation reports an angle of exactly 0 and a translation
// that a rotating scene does not bias (also when the texture is all on one
// side of the frame); similarity with harris recovers a known zoom.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "disstab/factory.hpp"
#include "disstab/stabilizer.hpp"
#include "path_metrics.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;

namespace {

const std::vector<MethodKind> kMethods = {MethodKind::KMeans, MethodKind::Block, MethodKind::Phase,
                                          MethodKind::Harris, MethodKind::Anisotropy};

const char* name_of(MethodKind m) {
    switch (m) {
        case MethodKind::KMeans:
            return "kmeans";
        case MethodKind::Block:
            return "block";
        case MethodKind::Phase:
            return "phase";
        case MethodKind::Harris:
            return "harris";
        case MethodKind::Anisotropy:
            return "anisotropy";
    }
    return "?";
}

StabilizerConfig config_for(MethodKind method, MotionModel model) {
    StabilizerConfig c;
    c.method = method;
    c.smoother = SmootherKind::None;
    c.motion_model = model;
    return c;
}

// Frames 0 and 1 of `scene` at these poses, through a Stabilizer; with
// flat_top the upper half of both frames is uniform grey (a sky: all the
// texture is below the centre).
MotionEstimate estimate(const synth::SyntheticScene& scene, const RigidTransform& p0,
                        const RigidTransform& p1, const StabilizerConfig& cfg, bool flat_top) {
    cv::Mat a = scene.render(p0, 0), b = scene.render(p1, 1);
    if (flat_top) {
        a(cv::Rect(0, 0, a.cols, a.rows / 2)).setTo(128);
        b(cv::Rect(0, 0, b.cols, b.rows / 2)).setTo(128);
    }
    Stabilizer stab(cfg);
    stab.push(a, LumaSource::Grey);
    stab.pop();
    stab.push(b, LumaSource::Grey);
    const auto r = stab.pop();
    EXPECT_TRUE(r);
    return r ? r->estimate : MotionEstimate{};
}

// A frame of `plane` seen through the similarity (zoom, angle) about the
// frame centre then shifted by t: plane point x appears at
// zoom R (x - pc) + c + t.
cv::Mat similar_view(const cv::Mat& plane, cv::Size size, double zoom, double angle_rad,
                     cv::Point2d t) {
    const cv::Point2d c = frame_centre(size), pc = frame_centre(plane.size());
    const double a = std::cos(angle_rad) * zoom, b = std::sin(angle_rad) * zoom;
    const cv::Matx23d m(a, -b, c.x + t.x - (a * pc.x - b * pc.y),  //
                        b, a, c.y + t.y - (b * pc.x + a * pc.y));
    cv::Mat out;
    cv::warpAffine(plane, out, cv::Mat(m), size, cv::INTER_CUBIC, cv::BORDER_REFLECT);
    return out;
}

}  // namespace

// Rotation 1.2 deg plus a translation between the frames; the translation
// is that of the frame centre (the motion convention). Every method under
// motion-model=translation: angle exactly 0, translation within 0.1 px of
// the truth, also with the texture all in the lower half (where a fit
// without rotation sees the rotation as a sideways shift: 1.2 deg at 120 px
// below the centre is 2.5 px).
TEST(MotionModel, TranslationIsExactlyRotationFreeAndUnbiased) {
    const synth::SyntheticScene scene({640, 480}, 21);
    const RigidTransform pose0{2.0, -1.0, rad_from_deg(0.2)};
    const RigidTransform pose1 = compose(RigidTransform{3.0, -2.0, rad_from_deg(1.2)}, pose0);
    const RigidTransform truth = synth::motion_between(pose0, pose1);
    for (bool flat_top : {false, true})
        for (MethodKind m : kMethods) {
            const MotionEstimate e =
                estimate(scene, pose0, pose1, config_for(m, MotionModel::Translation), flat_top);
            std::printf(
                "[ %-10s ] %s translation model: dx %+.3f dy %+.3f px (errors), angle %g, conf "
                "%.2f\n",
                name_of(m), flat_top ? "sky " : "full", e.motion.dx_px - truth.dx_px,
                e.motion.dy_px - truth.dy_px, e.motion.angle_rad, e.confidence);
            EXPECT_TRUE(e.ok) << name_of(m) << (flat_top ? " sky" : "");
            EXPECT_EQ(e.motion.angle_rad, 0.0) << name_of(m);
            EXPECT_EQ(e.scale, 1.0) << name_of(m);
            EXPECT_NEAR(e.motion.dx_px, truth.dx_px, 0.1) << name_of(m) << (flat_top ? " sky" : "");
            EXPECT_NEAR(e.motion.dy_px, truth.dy_px, 0.1) << name_of(m) << (flat_top ? " sky" : "");
        }
}

// The same pair under rigid: the rotation is there to be found (so the
// translation test above is not passing on a scene without rotation).
TEST(MotionModel, RigidFindsTheRotationTranslationLeavesOut) {
    const synth::SyntheticScene scene({640, 480}, 21);
    const RigidTransform pose0{2.0, -1.0, rad_from_deg(0.2)};
    const RigidTransform pose1 = compose(RigidTransform{3.0, -2.0, rad_from_deg(1.2)}, pose0);
    const RigidTransform truth = synth::motion_between(pose0, pose1);
    for (MethodKind m : kMethods) {
        const MotionEstimate e =
            estimate(scene, pose0, pose1, config_for(m, MotionModel::Rigid), false);
        EXPECT_NEAR(deg_from_rad(e.motion.angle_rad), deg_from_rad(truth.angle_rad), 0.1)
            << name_of(m);
        EXPECT_EQ(e.scale, 1.0) << name_of(m);
    }
}

// Along a sequence: the path under translation has no rotation at all, and
// the correction none either (the output keeps the camera's roll).
TEST(MotionModel, TranslationPathAndCorrectionHaveNoRotation) {
    synth::SyntheticScene scene({320, 240}, 5);
    synth::ShakeProfile profile;
    profile.jitter_px = 3;
    profile.jitter_deg = 0.8;
    const auto poses = synth::camera_path(profile, 12);
    StabilizerConfig cfg;
    cfg.motion_model = MotionModel::Translation;
    Stabilizer stab(cfg);
    for (int i = 0; i < 12; ++i) {
        stab.push(scene.render(poses[i], i), LumaSource::Grey);
        const auto r = stab.pop();
        ASSERT_TRUE(r);
        EXPECT_EQ(r->raw_path.angle_rad, 0.0);
        EXPECT_EQ(r->smoothed_path.angle_rad, 0.0);
        EXPECT_EQ(r->correction.angle_rad, 0.0);
        EXPECT_EQ(r->zoom, 1.0);
    }
}

// harris under similarity reports the zoom between two frames; the
// translation and angle stay right (in ZoomedTransform's form, t / zoom).
TEST(MotionModel, SimilarityWithHarrisRecoversAKnownZoom) {
    const cv::Mat plane = synth::textured_image({720, 540}, 12);
    const cv::Size size(480, 360);
    for (double zoom : {1.03, 0.98, 1.0}) {
        const double angle = rad_from_deg(0.6);
        const cv::Point2d shift(2.5, -1.5);
        const cv::Mat a = similar_view(plane, size, 1.0, 0.0, {0, 0});
        const cv::Mat b = similar_view(plane, size, zoom, angle, shift);
        Stabilizer stab(config_for(MethodKind::Harris, MotionModel::Similarity));
        stab.push(a, LumaSource::Grey);
        stab.pop();
        stab.push(b, LumaSource::Grey);
        const auto r = stab.pop();
        ASSERT_TRUE(r);
        const MotionEstimate& e = r->estimate;
        std::printf(
            "[ harris     ] zoom %.3f: estimated %.5f, dx %+.3f dy %+.3f angle %+.4f deg "
            "(errors)\n",
            zoom, e.scale, e.motion.dx_px - shift.x / zoom, e.motion.dy_px - shift.y / zoom,
            deg_from_rad(e.motion.angle_rad) - 0.6);
        ASSERT_TRUE(e.ok);
        EXPECT_NEAR(e.scale, zoom, 0.002);
        EXPECT_NEAR(e.motion.dx_px, shift.x / zoom, 0.2);
        EXPECT_NEAR(e.motion.dy_px, shift.y / zoom, 0.2);
        EXPECT_NEAR(deg_from_rad(e.motion.angle_rad), 0.6, 0.05);
        EXPECT_NEAR(r->raw_zoom, zoom, 0.002);
        // The content point p of frame a appears at c + s (R (p - c) + t) in b.
        const cv::Point2d c = frame_centre(size), p(40, 300);
        const cv::Point2d want(
            c.x + zoom * (std::cos(angle) * (p.x - c.x) - std::sin(angle) * (p.y - c.y)) + shift.x,
            c.y + zoom * (std::sin(angle) * (p.x - c.x) + std::cos(angle) * (p.y - c.y)) + shift.y);
        const cv::Point2d got = apply(ZoomedTransform{e.motion, e.scale}, p, c);
        EXPECT_NEAR(got.x, want.x, 0.3);
        EXPECT_NEAR(got.y, want.y, 0.3);
    }
    // Under rigid the same zoom is not reported.
    Stabilizer rigid(config_for(MethodKind::Harris, MotionModel::Rigid));
    rigid.push(similar_view(plane, size, 1.0, 0.0, {0, 0}), LumaSource::Grey);
    rigid.pop();
    rigid.push(similar_view(plane, size, 1.03, 0.0, {0, 0}), LumaSource::Grey);
    EXPECT_EQ(rigid.pop()->estimate.scale, 1.0);
}

// Under similarity a zoom jitter is smoothed like the rest of the path: the
// zoom the output shows (correction zoom x camera zoom) shakes much less
// than the camera's.
TEST(MotionModel, SimilaritySmoothsAZoomJitter) {
    const cv::Mat plane = synth::textured_image({720, 540}, 3);
    const cv::Size size(480, 360);
    StabilizerConfig cfg = config_for(MethodKind::Harris, MotionModel::Similarity);
    cfg.smoother = SmootherKind::Kalman;
    Stabilizer stab(cfg);
    std::vector<double> camera, shown;
    const int n = 40;
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 + 0.015 * std::sin(i * 2.1) + 0.01 * std::cos(i * 1.3);
        stab.push(similar_view(plane, size, z, 0.0, {0, 0}), LumaSource::Grey);
        const auto r = stab.pop();
        ASSERT_TRUE(r);
        camera.push_back(std::log(z));
        shown.push_back(std::log(z * r->zoom));
    }
    const double in = test::high_pass_rms(camera, 3), out = test::high_pass_rms(shown, 3);
    std::printf("zoom jitter (log, high-pass RMS): camera %.5f, output %.5f\n", in, out);
    EXPECT_LT(out, in / 3);
}

// Methods without a zoom fit run rigid under similarity: scale 1 exactly.
TEST(MotionModel, SimilarityElsewhereIsRigid) {
    const synth::SyntheticScene scene({640, 480}, 21);
    const RigidTransform pose0{0, 0, 0}, pose1{3.0, -2.0, rad_from_deg(0.8)};
    const RigidTransform truth = synth::motion_between(pose0, pose1);
    for (MethodKind m :
         {MethodKind::KMeans, MethodKind::Block, MethodKind::Phase, MethodKind::Anisotropy}) {
        const MotionEstimate e =
            estimate(scene, pose0, pose1, config_for(m, MotionModel::Similarity), false);
        EXPECT_EQ(e.scale, 1.0) << name_of(m);
        EXPECT_NEAR(deg_from_rad(e.motion.angle_rad), deg_from_rad(truth.angle_rad), 0.1)
            << name_of(m);
    }
}
