// The named shake profiles of tools/disstab-shake (--profile), in one place so
// that benches working on the true camera path (bench/smoother_tradeoff.cpp)
// use exactly the shake the generated comparison clips carry.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "synthetic/synthetic_scene.hpp"

namespace disstab::synth {

struct ShakePreset {
    const char* name;
    const char* what;
    ShakeProfile profile;  ///< amplitudes for a 640-px-wide frame; seed and fps unset
    int objects;           ///< moving objects disstab-shake draws (0..3)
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
inline std::uint64_t profile_seed(std::uint64_t option_seed) { return option_seed * 7919 + 7; }

}  // namespace disstab::synth
