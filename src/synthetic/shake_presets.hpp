// The named shake profiles of tools/disstab-shake (--profile), in one place so
// that benches working on the true camera path (bench/smoother_tradeoff.cpp)
// use exactly the shake the generated comparison clips carry.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "synthetic/synthetic_scene.hpp"

namespace disstab::synth {

// Which objects a preset puts in the scene (make_objects()).
enum class ObjectLayout {
    Standard,  // up to 3: 13%, 3% and 3% of the frame, crossing it
    Large,     // one textured object over 50% of the frame, shaken by hand
};

// How the scene looks, on top of the shake: the hard cases of issue 12.
struct SceneLook {
    // Contrast of the synthetic background, 1: the texture as it is; lower
    // squeezes it towards mean_grey (0.04: a plain tablecloth, 0.15: a wall,
    // sky or snow with faint detail). Objects keep their full contrast.
    double contrast = 1.0;
    double mean_grey = 128.0;
    // Sensor noise: Gaussian, this many grey levels RMS, new every frame (the
    // shaken clip only: the clean render is the noiseless reference).
    double noise_grey = 0.0;
    // Motion blur: the exposure lasts this fraction of the frame interval,
    // centred on the frame's time, so the blurred frame is centred on its
    // true pose; averaged over blur_samples poses along the path.
    double shutter = 0.0;
    int blur_samples = 9;
    double fps = 30.0;  // the preset's frame rate (--fps overrides it)
    ObjectLayout layout = ObjectLayout::Standard;
};

struct ShakePreset {
    const char* name;
    const char* what;
    ShakeProfile profile;  ///< amplitudes for a 640-px-wide frame; seed and fps unset
    int objects;           ///< moving objects disstab-shake draws (0..3)
    SceneLook look = {};   ///< how disstab-shake renders the scene (issue 12's hard cases)
};

/// Every preset, in disstab-shake's --help order.
const std::vector<ShakePreset>& shake_presets();

/// The preset of this name, or nullptr.
const ShakePreset* find_shake_preset(const std::string& name);

/// The profile disstab-shake renders for a preset at `width` pixels, `fps`
/// and its --seed: amplitudes scaled by width/640 (unless !scale_with_width),
/// and the seed mapped as the tool maps it, so that camera_path() of the
/// result is the pose column of its truth CSV.
ShakeProfile preset_profile(const ShakePreset& preset, int width, double fps, std::uint64_t seed,
                            bool scale_with_width = true);

/// The same scaling alone (disstab-shake applies its overrides after it).
void scale_to_width(ShakeProfile& profile, int width);

/// disstab-shake's --seed -> ShakeProfile::seed.
inline std::uint64_t profile_seed(std::uint64_t option_seed) {
    return option_seed * 7919 + 7;
}

}  // namespace disstab::synth
