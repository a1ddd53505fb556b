// The hard scenes of issue 12, rendered with their ground truth, for the
// core and element tests (tests/core/test_hard_scenes.cpp,
// tests/element/test_hard_scenes.cpp): a textured object over half of the
// frame on a plain, noisy background; weak texture everywhere; extreme
// shake with motion blur; a sudden fast pan. Amplitudes are for 480 px wide.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "disstab/rigid_transform.hpp"
#include "synthetic/synthetic_scene.hpp"

namespace disstab::test {

constexpr int kHardSceneFrames = 40;

struct HardScene {
    double contrast = 1.0;      ///< of the background texture
    double noise_grey = 0.0;    ///< per-frame sensor noise, RMS
    bool large_object = false;  ///< a textured object over 50% of the frame
    double shutter = 0.0;       ///< motion blur: exposure / frame interval
    synth::ShakeProfile shake;
    int frames = kHardSceneFrames;
};

namespace detail {

inline cv::Mat render(const cv::Mat& plane, const RigidTransform& pose, cv::Size kSize) {
    const cv::Point2d fc = frame_centre(kSize), pc = frame_centre(plane.size());
    cv::Matx23d m = to_matrix(inverse(pose), fc);
    m(0, 2) += pc.x - fc.x;
    m(1, 2) += pc.y - fc.y;
    cv::Mat f;
    cv::warpAffine(plane, f, cv::Mat(m), kSize, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REFLECT);
    return f;
}

}  // namespace detail

/// The frames of scene `s` at `kSize`, and the camera's poses (the truth).
inline std::vector<cv::Mat> render_hard_scene(const HardScene& s, cv::Size kSize,
                                              std::vector<RigidTransform>& poses) {
    const cv::Size plane_size(kSize.width * 3 / 2, kSize.height * 3 / 2);
    cv::Mat plane = synth::textured_image(plane_size, 5);
    plane.convertTo(plane, -1, s.contrast, 150.0 * (1.0 - s.contrast));
    const cv::Rect object_rect(int(0.15 * kSize.width), int(0.14 * kSize.height),
                               int(0.70 * kSize.width), int(0.72 * kSize.height));  // 50%
    const cv::Mat object_tex = synth::textured_image(object_rect.size(), 77);
    poses = synth::camera_path(s.shake, s.frames);
    const auto render = [&](const cv::Mat& pl, const RigidTransform& pose) {
        return detail::render(pl, pose, kSize);
    };
    std::vector<cv::Mat> frames;
    for (int i = 0; i < int(poses.size()); ++i) {
        cv::Mat frame;
        if (s.shutter > 0 && i > 0) {
            cv::Mat acc = cv::Mat::zeros(kSize, CV_32F), f32;
            const int k = 7;
            for (int j = 0; j < k; ++j) {
                const double f = 1.0 - s.shutter * j / (k - 1);  // back along the path
                const RigidTransform p{
                    poses[i - 1].dx_px + f * (poses[i].dx_px - poses[i - 1].dx_px),
                    poses[i - 1].dy_px + f * (poses[i].dy_px - poses[i - 1].dy_px),
                    poses[i - 1].angle_rad + f * (poses[i].angle_rad - poses[i - 1].angle_rad)};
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
            const cv::Point2d own(9.0 * std::sin(2 * M_PI * i / 20.0),
                                  5.0 * std::sin(2 * M_PI * i / 15.0));
            const cv::Matx23d m(1, 0, object_rect.x + own.x, 0, 1, object_rect.y + own.y);
            cv::Mat obj;
            cv::warpAffine(object_tex, obj, cv::Mat(m), kSize, cv::INTER_LINEAR,
                           cv::BORDER_CONSTANT);
            cv::Mat mask;
            cv::warpAffine(cv::Mat(object_tex.size(), CV_8U, cv::Scalar(255)), mask, cv::Mat(m),
                           kSize, cv::INTER_NEAREST, cv::BORDER_CONSTANT);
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
        frames.push_back(frame);
    }
    return frames;
}

inline HardScene large_object_on_plain() {
    HardScene s;
    s.contrast = 0.04;
    s.noise_grey = 1.5;
    s.large_object = true;
    s.shake.jitter_px = 3.0;
    s.shake.jitter_deg = 0.3;
    s.shake.correlation_frames = 2.0;
    return s;
}

inline HardScene weak_texture() {
    HardScene s;
    s.contrast = 0.15;
    s.noise_grey = 2.0;
    s.shake.jitter_px = 3.0;
    s.shake.jitter_deg = 0.3;
    s.shake.correlation_frames = 2.0;
    return s;
}

/// How an estimator does on the weak-texture scene at another contrast and
/// noise: the scene at 640x480, estimated at the element's analysis size
/// (320x240, area-averaged), errors in full-resolution pixels.
struct WeakTextureRun {
    double rms_px = 0.0;  ///< every pair; a pair without an estimate counts as motion 0
    int estimated = 0, pairs = 0;
};

template <class Estimator>
WeakTextureRun weak_texture_run(Estimator& est, double contrast, double noise_grey) {
    HardScene s = weak_texture();
    s.contrast = contrast;
    s.noise_grey = noise_grey;
    s.frames = 25;
    std::vector<RigidTransform> poses;
    const std::vector<cv::Mat> frames = render_hard_scene(s, cv::Size(640, 480), poses);
    cv::Mat prev, curr;
    WeakTextureRun out;
    double err2 = 0.0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        cv::resize(frames[i], curr, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
        if (i > 0) {
            const auto e = est.estimate(prev, curr);
            const RigidTransform truth = synth::motion_between(poses[i - 1], poses[i]);
            err2 += std::pow(2 * e.motion.dx_px - truth.dx_px, 2) +
                    std::pow(2 * e.motion.dy_px - truth.dy_px, 2);
            out.estimated += e.ok ? 1 : 0;
            ++out.pairs;
        }
        cv::swap(prev, curr);
    }
    out.rms_px = std::sqrt(err2 / std::max(1, out.pairs));
    return out;
}

inline HardScene extreme_shake_with_blur() {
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
inline HardScene sudden_fast_pan() {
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

}  // namespace disstab::test
