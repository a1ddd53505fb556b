#include "plan/causal_gimbal.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace disstab {

CausalGimbal::CausalGimbal(const PlannerOptions& options, double crop_budget)
    : options_(options), crop_budget_(crop_budget) {
    if (!(options_.causal_sigma_frames > 0))
        throw std::invalid_argument("causal sigma must be positive");
}

void CausalGimbal::set_frame_size(cv::Size size) {
    if (size == size_) return;
    size_ = size;
    budget_ = CropBudget::for_frame(crop_budget_, size_);
}

void CausalGimbal::retune(const StabilizerConfig& config) {
    options_ = config.planner;
    crop_budget_ = config.border.crop_budget;
    budget_ = CropBudget::for_frame(crop_budget_, size_);
}

void CausalGimbal::reset() {
    recent_.clear();
    ready_.clear();
}

void CausalGimbal::push(const RigidTransform& raw_path) {
    const double sigma = std::max(0.5, options_.causal_sigma_frames);
    const std::size_t window = std::size_t(std::ceil(3.0 * sigma)) + 1;
    recent_.push_back(raw_path);
    while (recent_.size() > window) recent_.pop_front();
    // Weighted sums over d = 0 (now) .. back, time t = -d.
    double sw = 0, st = 0, stt = 0, sv[3] = {0, 0, 0}, stv[3] = {0, 0, 0};
    const std::size_t n = recent_.size();
    for (std::size_t d = 0; d < n; ++d) {
        const RigidTransform& r = recent_[n - 1 - d];
        const double w = std::exp(-double(d * d) / (2.0 * sigma * sigma));
        const double t = -double(d);
        const double v[3] = {r.dx_px, r.dy_px, r.angle_rad};
        sw += w, st += w * t, stt += w * t * t;
        for (int i = 0; i < 3; ++i) sv[i] += w * v[i], stv[i] += w * t * v[i];
    }
    const double t_mean = st / sw;
    const double t_var = stt / sw - t_mean * t_mean;
    double out[3];
    for (int i = 0; i < 3; ++i) {
        const double mean = sv[i] / sw;
        const double slope = t_var > 1e-9 ? (stv[i] / sw - t_mean * mean) / t_var : 0.0;
        // The line at t = 0 is mean - slope * t_mean; trend_share of the way there.
        out[i] = mean - options_.causal_trend_share * slope * t_mean;
    }
    ready_.push_back(within_budget({out[0], out[1], out[2]}, raw_path, budget_));
}

std::optional<RigidTransform> CausalGimbal::pop_smoothed() {
    if (ready_.empty()) return std::nullopt;
    const RigidTransform r = ready_.front();
    ready_.pop_front();
    return r;
}

}  // namespace disstab
