#include "trust/correction_easing.hpp"

#include <algorithm>

namespace disstab {

double CorrectionEasing::next(double confidence) {
    if (!options_.enabled) return 1.0;
    const double a = 1.0 / std::max(1.0, options_.memory_frames);
    mean_ += a * (confidence - mean_);
    const double span = std::max(1e-9, options_.high - options_.low);
    const double target = std::clamp((mean_ - options_.low) / span, 0.0, 1.0);
    gain_ += std::clamp(target - gain_, -options_.max_step, options_.max_step);
    return gain_;
}

void CorrectionEasing::reset() {
    mean_ = options_.high;
    gain_ = 1.0;
}

RigidTransform eased(const RigidTransform& t, double gain) {
    if (gain >= 1.0) return t;
    return {t.dx_px * gain, t.dy_px * gain, t.angle_rad * gain};
}

}  // namespace disstab
