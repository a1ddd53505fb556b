// The synthetic sequences of the accuracy benchmarks (method_accuracy.cpp,
// and bench_kmeans.cpp --accuracy at other sizes): the same five shake
// cases as docs/accuracy.md, rendered at any size. At a size other than
// 640x480 the jitter and the object scale with the width, so the same
// picture is seen at another resolution.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "disstab/rigid_transform.hpp"
#include "synthetic/synthetic_scene.hpp"

namespace disstab::bench {

struct Sequence {
    const char* name;
    const char* slug;  ///< short name, for file names
    double jitter_px, jitter_deg;
    bool object;
    double noise_sigma;
};

inline const std::vector<Sequence>& accuracy_sequences() {
    static const std::vector<Sequence> sequences = {
        {"translation only", "translation", 5.0, 0.0, false, 0.0},
        {"rotation only", "rotation", 0.0, 1.0, false, 0.0},
        {"translation and rotation", "both", 5.0, 0.8, false, 0.0},
        {"with a moving object (20%)", "object", 5.0, 0.8, true, 0.0},
        {"with sensor noise (sigma 8)", "noise", 5.0, 0.8, false, 8.0},
    };
    return sequences;
}

struct RenderedSequence {
    synth::SyntheticScene scene;
    std::vector<RigidTransform> poses;
    std::vector<cv::Mat> images;
};

/// `frames` frames of `seq` at `size`: scene seed 41, shake seed 23, noise
/// seed 5 (the figures in docs/ depend on them).
inline RenderedSequence render_sequence(const Sequence& seq, cv::Size size, int frames) {
    const double k = size.width / 640.0;
    RenderedSequence out{synth::SyntheticScene(size, 41), {}, {}};
    if (seq.object)
        out.scene.add_object(
            {cv::Rect2d(300 * k, 150 * k, 256 * k, 240 * k), cv::Point2d(-8 * k, 3 * k), 77});
    synth::ShakeProfile profile;
    profile.jitter_px = seq.jitter_px * k;
    profile.jitter_deg = seq.jitter_deg;
    profile.correlation_frames = 1.0;
    profile.seed = 23;
    out.poses = synth::camera_path(profile, frames);
    out.images.resize(frames);
    cv::RNG rng(5);
    for (int i = 0; i < frames; ++i) {
        out.images[i] = out.scene.render(out.poses[i], i);
        if (seq.noise_sigma > 0) {
            cv::Mat noise(size, CV_16S);
            rng.fill(noise, cv::RNG::NORMAL, 0, seq.noise_sigma);
            cv::add(out.images[i], noise, out.images[i], cv::noArray(), CV_8U);
        }
    }
    return out;
}

}  // namespace disstab::bench
