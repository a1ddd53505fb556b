#include "synthetic/shake_presets.hpp"

namespace disstab::synth {

namespace {

ShakeProfile make_profile(double jitter_px, double jitter_deg, double correlation, double vib_hz,
                          cv::Point2d vib_px, double vib_deg, cv::Point2d pan, int pan_start,
                          double sway_px, double sway_period) {
    ShakeProfile p;
    p.jitter_px = jitter_px;
    p.jitter_deg = jitter_deg;
    p.correlation_frames = correlation;
    p.vibration_hz = vib_hz;
    p.vibration_px = vib_px;
    p.vibration_deg = vib_deg;
    p.pan_px_per_frame = pan;
    p.pan_start_frame = pan_start;
    p.sway_px = sway_px;
    p.sway_period_frames = sway_period;
    return p;
}

ShakeProfile with_whip(ShakeProfile p, int start, cv::Point2d px_per_frame, int frames, int ramp) {
    p.whip_start_frame = start;
    p.whip_px_per_frame = px_per_frame;
    p.whip_frames = frames;
    p.whip_ramp_frames = ramp;
    return p;
}

SceneLook make_look(double contrast, double mean_grey, double noise_grey, double shutter,
                    double fps, ObjectLayout layout) {
    SceneLook l;
    l.contrast = contrast;
    l.mean_grey = mean_grey;
    l.noise_grey = noise_grey;
    l.shutter = shutter;
    l.fps = fps;
    l.layout = layout;
    return l;
}

}  // namespace

const std::vector<ShakePreset>& shake_presets() {
    // Amplitudes are for 640x480 and scale with the frame width
    // (scale_to_width()); frequencies are in Hz, correlation and periods in frames.
    static const std::vector<ShakePreset> all = {
        {"handheld-walk", "walking with a handheld camera: jitter, step bob, slow pan and sway",
         make_profile(2.5, 0.35, 3.0, 1.8, {1.0, 3.5}, 0.3, {0.6, 0.0}, 0, 12.0, 150.0), 0},
        {"uav-vibration", "UAV: fine jitter plus motor vibration, steady diagonal drift",
         make_profile(0.8, 0.1, 1.0, 8.5, {2.5, 3.0}, 0.4, {1.2, 0.4}, 0, 0.0, 120.0), 0},
        {"strong-shake", "violent shake: large, fast jitter, slow pan",
         make_profile(10.0, 1.5, 2.0, 0.0, {0.0, 0.0}, 0.0, {0.5, 0.0}, 0, 0.0, 120.0), 0},
        {"pan", "mild jitter, fast pan starting at frame 30 (a velocity step: tests lag)",
         make_profile(2.0, 0.25, 2.0, 0.0, {0.0, 0.0}, 0.0, {3.0, 0.0}, 30, 0.0, 120.0), 0},
        {"moving-objects", "moderate jitter, slow pan, 3 large objects moving in the scene",
         make_profile(4.0, 0.5, 2.0, 0.0, {0.0, 0.0}, 0.0, {0.5, 0.0}, 0, 0.0, 120.0), 3},
        // The hard cases of issue 12: which motion is the camera's when the
        // background says little, and what to do when nothing can be trusted.
        {"large-object-plain",
         "a textured object over 50% of the frame, shaken by hand, over a plain, noisy background",
         make_profile(4.0, 0.4, 2.0, 0.0, {0.0, 0.0}, 0.0, {0.0, 0.0}, 0, 0.0, 120.0), 1,
         make_look(0.04, 170.0, 1.5, 0.0, 30.0, ObjectLayout::Large)},
        {"weak-texture",
         "a low-contrast wall / sky / snow / ceiling with sensor noise, handheld shake, slow pan",
         make_profile(3.0, 0.3, 2.0, 0.0, {0.0, 0.0}, 0.0, {0.4, 0.1}, 0, 0.0, 120.0), 0,
         make_look(0.15, 140.0, 2.0, 0.0, 30.0, ObjectLayout::Standard)},
        {"extreme-shake",
         "15-25 px of shake per frame at 10 fps, with motion blur (half-frame shutter)",
         make_profile(11.0, 0.8, 0.5, 0.0, {0.0, 0.0}, 0.0, {0.5, 0.0}, 0, 0.0, 120.0), 0,
         make_look(1.0, 128.0, 1.0, 0.5, 10.0, ObjectLayout::Standard)},
        {"whip-pan",
         "mild jitter, still, then a sudden fast pan (24 px/frame for 16 frames) at frame 60",
         with_whip(make_profile(2.0, 0.25, 2.0, 0.0, {0.0, 0.0}, 0.0, {0.0, 0.0}, 0, 0.0, 120.0),
                   60, {24.0, 2.0}, 16, 3),
         0, make_look(1.0, 128.0, 1.0, 0.25, 30.0, ObjectLayout::Standard)},
    };
    return all;
}

const ShakePreset* find_shake_preset(const std::string& name) {
    for (const auto& p : shake_presets())
        if (name == p.name) return &p;
    return nullptr;
}

void scale_to_width(ShakeProfile& profile, int width) {
    const double s = width / 640.0;
    profile.jitter_px *= s;
    profile.vibration_px *= s;
    profile.pan_px_per_frame *= s;
    profile.sway_px *= s;
    profile.whip_px_per_frame *= s;
}

ShakeProfile preset_profile(const ShakePreset& preset, int width, double fps, std::uint64_t seed,
                            bool scale_with_width) {
    ShakeProfile p = preset.profile;
    if (scale_with_width) scale_to_width(p, width);
    p.fps = fps;
    p.seed = profile_seed(seed);
    return p;
}

}  // namespace disstab::synth
