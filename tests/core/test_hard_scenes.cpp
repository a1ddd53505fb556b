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
#include "path_metrics.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;
using disstab::test::high_pass_rms;

namespace {

constexpr int kFrames = 40;
const cv::Size kSize(480, 360);

struct HardScene {
    double contrast = 1.0;       ///< of the background texture
    double noise_grey = 0.0;     ///< per-frame sensor noise, RMS
    bool large_object = false;   ///< a textured object over 50% of the frame
    double shutter = 0.0;        ///< motion blur: exposure / frame interval
    synth::ShakeProfile shake;
    int frames = kFrames;
};

struct Outcome {
    double motion_rms_px = 0.0;  ///< per-frame estimate against the truth
    double reduction = 0.0;      ///< input's high-passed shake / output's (x and y pooled)
};

cv::Mat render(const cv::Mat& plane, const RigidTransform& pose) {
    const cv::Point2d fc = frame_centre(kSize), pc = frame_centre(plane.size());
    cv::Matx23d m = to_matrix(inverse(pose), fc);
    m(0, 2) += pc.x - fc.x;
    m(1, 2) += pc.y - fc.y;
    cv::Mat f;
    cv::warpAffine(plane, f, cv::Mat(m), kSize, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REFLECT);
    return f;
}

Outcome run(MethodKind method, const HardScene& s) {
    const cv::Size plane_size(kSize.width * 3 / 2, kSize.height * 3 / 2);
    cv::Mat plane = synth::textured_image(plane_size, 5);
    plane.convertTo(plane, -1, s.contrast, 150.0 * (1.0 - s.contrast));
    const cv::Rect object_rect(int(0.15 * kSize.width), int(0.14 * kSize.height),
                               int(0.70 * kSize.width), int(0.72 * kSize.height));  // 50%
    const cv::Mat object_tex = synth::textured_image(object_rect.size(), 77);
    const auto poses = synth::camera_path(s.shake, s.frames);

    StabilizerConfig config;
    config.method = method;
    Stabilizer stab(config);
    double err2 = 0.0;
    int counted = 0;
    std::vector<double> in_x, in_y, out_x, out_y;
    const int frames = int(poses.size());
    for (int i = 0; i < frames; ++i) {
        cv::Mat frame;
        if (s.shutter > 0 && i > 0) {
            cv::Mat acc = cv::Mat::zeros(kSize, CV_32F), f32;
            const int k = 7;
            for (int j = 0; j < k; ++j) {
                const double f = 1.0 - s.shutter * j / (k - 1);  // back along the path
                const RigidTransform p{poses[i - 1].dx_px + f * (poses[i].dx_px - poses[i - 1].dx_px),
                                       poses[i - 1].dy_px + f * (poses[i].dy_px - poses[i - 1].dy_px),
                                       poses[i - 1].angle_rad +
                                           f * (poses[i].angle_rad - poses[i - 1].angle_rad)};
                render(plane, p).convertTo(f32, CV_32F);
                acc += f32;
            }
            acc.convertTo(frame, CV_8U, 1.0 / k);
        } else {
            frame = render(plane, poses[i]);
        }
        if (s.large_object) {
            // Held in front of the camera: its own motion in the frame, a
            // hand's shake of up to 3 px/frame.
            const cv::Point2d own(9.0 * std::sin(2 * M_PI * i / 20.0), 5.0 * std::sin(2 * M_PI * i / 15.0));
            const cv::Matx23d m(1, 0, object_rect.x + own.x, 0, 1, object_rect.y + own.y);
            cv::Mat obj;
            cv::warpAffine(object_tex, obj, cv::Mat(m), kSize, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
            cv::Mat mask;
            cv::warpAffine(cv::Mat(object_tex.size(), CV_8U, cv::Scalar(255)), mask, cv::Mat(m), kSize,
                           cv::INTER_NEAREST, cv::BORDER_CONSTANT);
            obj.copyTo(frame, mask);
        }
        if (s.noise_grey > 0) {
            cv::Mat noise(kSize, CV_32F), f32;
            cv::RNG rng(1000 + i);
            rng.fill(noise, cv::RNG::NORMAL, 0.0, s.noise_grey);
            frame.convertTo(f32, CV_32F);
            f32 += noise;
            f32.convertTo(frame, CV_8U);
        }
        stab.push(frame, LumaSource::Grey);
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
    case MethodKind::KMeans: return "kmeans";
    case MethodKind::Block: return "block";
    case MethodKind::Phase: return "phase";
    case MethodKind::Harris: return "harris";
    case MethodKind::Anisotropy: return "anisotropy";
    }
    return "?";
}

HardScene large_object_on_plain() {
    HardScene s;
    s.contrast = 0.04;
    s.noise_grey = 1.5;
    s.large_object = true;
    s.shake.jitter_px = 3.0;
    s.shake.jitter_deg = 0.3;
    s.shake.correlation_frames = 2.0;
    return s;
}

HardScene weak_texture() {
    HardScene s;
    s.contrast = 0.15;
    s.noise_grey = 2.0;
    s.shake.jitter_px = 3.0;
    s.shake.jitter_deg = 0.3;
    s.shake.correlation_frames = 2.0;
    return s;
}

HardScene extreme_shake_with_blur() {
    HardScene s;
    s.shutter = 0.5;
    s.noise_grey = 1.0;
    s.shake.jitter_px = 8.0;  // ~13 px/frame at 480 px wide: 15-25 at 640 and above
    s.shake.jitter_deg = 0.6;
    s.shake.correlation_frames = 0.5;
    return s;
}

// Still, then 18 px/frame (24 at 640 wide) for 12 frames: the estimate
// must follow the pan, not be doubted for its sudden change.
HardScene sudden_fast_pan() {
    HardScene s;
    s.noise_grey = 1.0;
    s.shutter = 0.25;
    s.shake.jitter_px = 1.5;
    s.shake.jitter_deg = 0.2;
    s.shake.correlation_frames = 2.0;
    s.shake.whip_start_frame = 15;
    s.shake.whip_px_per_frame = {18.0, 1.5};
    s.shake.whip_frames = 12;
    s.shake.whip_ramp_frames = 3;
    s.frames = 45;
    return s;
}

}  // namespace

// Following the object would leave its own motion, 3.5 px RMS here, in the
// estimate (every method did before the border check, src/trust/).
TEST(HardScenes, EveryMethodLeavesTheLargeObjectAlone) {
    for (MethodKind m : kMethods) {
        const Outcome r = run_and_print(m, large_object_on_plain(), "large-object-plain");
        EXPECT_LE(r.motion_rms_px, 3.2) << name(m);
        EXPECT_GE(r.reduction, 1.1) << name(m);
    }
}

TEST(HardScenes, WeakTextureIsNeverShakierThanTheInput) {
    for (MethodKind m : kMethods) {
        const Outcome r = run_and_print(m, weak_texture(), "weak-texture");
        EXPECT_GE(r.reduction, 1.0) << name(m) << " motion error " << r.motion_rms_px;
        // What finds the texture measures it well (0.08-0.09 px); what
        // does not (kmeans, block: confidence under the threshold) holds
        // and eases the correction to zero: exactly the input.
        if (r.reduction > 1.05) EXPECT_LE(r.motion_rms_px, 0.3) << name(m);
    }
}

TEST(HardScenes, ExtremeShakeWithBlurIsNeverShakierThanTheInput) {
    for (MethodKind m : kMethods) {
        const Outcome r = run_and_print(m, extreme_shake_with_blur(), "extreme-shake");
        EXPECT_GE(r.reduction, 1.5) << name(m) << " motion error " << r.motion_rms_px;
    }
}

TEST(HardScenes, ASuddenFastPanIsFollowed) {
    for (MethodKind m : kMethods) {
        const Outcome r = run_and_print(m, sudden_fast_pan(), "sudden-fast-pan");
        EXPECT_LE(r.motion_rms_px, 1.0) << name(m);
        EXPECT_GE(r.reduction, 2.0) << name(m) << " motion error " << r.motion_rms_px;
    }
}
