// Ground truth for the hard cases of issue 12, through the whole
// Stabilizer (the border check and the trust are stages of it, not of the
// estimators): a textured object over half of the frame on a plain, noisy
// background; weak texture everywhere; extreme shake with motion blur; a
// sudden fast pan. For every method at its defaults: the motion error
// against the truth, and that the output is never shakier than the input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgproc.hpp>

#include "disstab/stabilizer.hpp"
#include "hard_scene_frames.hpp"
#include "path_metrics.hpp"

using namespace disstab;
using namespace disstab::test;

namespace {

const cv::Size kSize(480, 360);

struct Outcome {
    double motion_rms_px = 0.0;  ///< per-frame estimate against the truth
    double reduction = 0.0;      ///< input's high-passed shake / output's (x and y pooled)
};

Outcome run(MethodKind method, const HardScene& s, bool border_check = true) {
    std::vector<RigidTransform> poses;
    const std::vector<cv::Mat> frames = render_hard_scene(s, kSize, poses);
    StabilizerConfig config;
    config.method = method;
    config.border_probe.enabled = border_check;
    Stabilizer stab(config);
    double err2 = 0.0;
    int counted = 0;
    std::vector<double> in_x, in_y, out_x, out_y;
    for (int i = 0; i < int(frames.size()); ++i) {
        stab.push(frames[i], LumaSource::Grey);
        const auto r = stab.pop();
        if (!r) ADD_FAILURE() << "no result for frame " << i;
        if (!r) continue;
        if (i > 0) {
            const RigidTransform truth = synth::motion_between(poses[i - 1], poses[i]);
            err2 += std::pow(r->estimate.motion.dx_px - truth.dx_px, 2) +
                    std::pow(r->estimate.motion.dy_px - truth.dy_px, 2);
            ++counted;
        }
        const RigidTransform shown = compose(r->correction, poses[i]);
        in_x.push_back(poses[i].dx_px);
        in_y.push_back(poses[i].dy_px);
        out_x.push_back(shown.dx_px);
        out_y.push_back(shown.dy_px);
    }
    Outcome out;
    out.motion_rms_px = std::sqrt(err2 / std::max(1, counted));
    const double in = std::hypot(high_pass_rms(in_x, 5), high_pass_rms(in_y, 5));
    const double o = std::hypot(high_pass_rms(out_x, 5), high_pass_rms(out_y, 5));
    out.reduction = in / std::max(1e-9, o);
    return out;
}

std::string name(MethodKind m);

// The figures, for docs/methods.md and for a failure's context.
Outcome run_and_print(MethodKind m, const HardScene& s, const char* scene) {
    const Outcome r = run(m, s);
    std::printf("%-22s %-10s motion error %.2f px RMS, reduction %.2fx\n", scene, name(m).c_str(),
                r.motion_rms_px, r.reduction);
    return r;
}

const MethodKind kMethods[] = {MethodKind::KMeans, MethodKind::Block, MethodKind::Phase,
                               MethodKind::Harris, MethodKind::Anisotropy};

std::string name(MethodKind m) {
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

}  // namespace

// 0.31-0.37 px RMS and 6.1-7.2x at 480x360 (analysis 240x180, 20-px ring).
TEST(HardScenes, EveryMethodLeavesTheLargeObjectAlone) {
    for (MethodKind m : kMethods) {
        const Outcome r = run_and_print(m, large_object_on_plain(), "large-object-plain");
        EXPECT_LE(r.motion_rms_px, 0.6) << name(m);
        EXPECT_GE(r.reduction, 4.0) << name(m);
    }
}

// The ablation: without the border's say every method follows the object
// (4.7 px RMS, 0.66x: shakier than the input); the temporal consistency and
// the easing alone change nothing here (docs/methods.md).
TEST(HardScenes, TheBorderCheckIsWhatLeavesTheObjectAlone) {
    const Outcome r = run(MethodKind::KMeans, large_object_on_plain(), false);
    std::printf("large-object-plain     kmeans without the border check: %.2f px RMS, %.2fx\n",
                r.motion_rms_px, r.reduction);
    EXPECT_GE(r.motion_rms_px, 3.0);
    EXPECT_LT(r.reduction, 1.0);
}

TEST(HardScenes, WeakTextureIsNeverShakierThanTheInput) {
    for (MethodKind m : kMethods) {
        const Outcome r = run_and_print(m, weak_texture(), "weak-texture");
        EXPECT_GE(r.reduction, 1.0) << name(m) << " motion error " << r.motion_rms_px;
        // What finds the texture measures it well (0.08-0.09 px; every
        // method now); what does not (kmeans and block did, before their
        // gates were made relative to the noise: confidence under the
        // threshold) holds and eases the correction to zero: exactly the
        // input.
        if (r.reduction > 1.05) {
            EXPECT_LE(r.motion_rms_px, 0.3) << name(m);
        }
    }
}

// The default method measures weak texture against its noise (it used to
// find no texture there, hold, and leave the input's shake: 4.03 px RMS,
// 1.00x): the camera to a tenth of a pixel, as phase, harris, anisotropy.
TEST(HardScenes, KMeansFollowsTheCameraOnWeakTexture) {
    const Outcome r = run_and_print(MethodKind::KMeans, weak_texture(), "weak-texture");
    EXPECT_LE(r.motion_rms_px, 0.3);
    EXPECT_GE(r.reduction, 4.0);
}

// So does block (it found a clear match in a handful of blocks per frame,
// 4.03 px RMS, 1.00x).
TEST(HardScenes, BlockFollowsTheCameraOnWeakTexture) {
    const Outcome r = run_and_print(MethodKind::Block, weak_texture(), "weak-texture");
    EXPECT_LE(r.motion_rms_px, 0.3);
    EXPECT_GE(r.reduction, 4.0);
}

// No bound on the motion error here: a half-frame shutter puts the image's
// centroid a quarter of a step behind the pose, so the motion the frames
// show differs from the poses' by a quarter of the change of the step
// (white-ish shake of ~13 px/frame: several px). The output is what counts.
TEST(HardScenes, ExtremeShakeWithBlurIsNeverShakierThanTheInput) {
    for (MethodKind m : kMethods) {
        const Outcome r = run_and_print(m, extreme_shake_with_blur(), "extreme-shake");
        EXPECT_GE(r.reduction, 2.2) << name(m) << " motion error " << r.motion_rms_px;
    }
}

TEST(HardScenes, ASuddenFastPanIsFollowed) {
    for (MethodKind m : kMethods) {
        const Outcome r = run_and_print(m, sudden_fast_pan(), "sudden-fast-pan");
        EXPECT_LE(r.motion_rms_px, 1.0) << name(m);
        EXPECT_GE(r.reduction, 2.5) << name(m) << " motion error " << r.motion_rms_px;
    }
}
