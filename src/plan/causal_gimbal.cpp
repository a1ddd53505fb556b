#include "plan/causal_gimbal.hpp"

#include "plan/fast_move.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace disstab {

CausalGimbal::CausalGimbal(const PlannerOptions& options, double crop_budget, int lookahead_frames)
    : options_(options), crop_budget_(crop_budget), lookahead_(lookahead_frames) {
    if (!(options_.causal_sigma_frames > 0))
        throw std::invalid_argument("causal sigma must be positive");
    if (lookahead_ < 0) throw std::invalid_argument("look-ahead must not be negative");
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
    fast_.clear();
    before_last_.reset();
    next_ = 0;
    ready_.clear();
    offset_ = {};
    last_correction_ = {};
    typical_motion_px_ = 0.0;
    motions_.clear();
}

void CausalGimbal::push(const RigidTransform& raw_path) {
    const bool have_previous = !recent_.empty();
    const double half_diagonal = 0.5 * std::hypot(double(size_.width), double(size_.height));
    const double motion =
        have_previous ? corner_motion_px(recent_.back(), raw_path, half_diagonal) : 0.0;
    // A fast move: a frame-to-frame motion far above the typical one and a
    // large share of the budget. No causal average can follow it (by the
    // time it has seen the move the correction is at the budget's edge,
    // and the output then jumps by the whole margin against the intended
    // view), so the gimbal lets it through: the correction of the previous
    // frame is held, and the average restarts from this frame.
    const double margin =
        budget_.limited ? std::min(budget_.margin_x_px, budget_.margin_y_px) : HUGE_VAL;
    bool fast = have_previous && is_fast_move(motion, typical_motion_px_, margin, options_);
    // A fast move goes on while its motions pass the ramp's test (a whip
    // pan's 20-26 px a frame straddle the full test's 6 x 3.4), and one that
    // builds up over two frames (a whip's 6 then 20 px) is fast once the two
    // motions together pass the test, the second at least a ramp's. Both
    // only where the two motions' translations go the same way (together at
    // least kAligned of their sum): a whip's do, where the shaky estimates
    // of a blurred jolt swing back and forth (picture_frame_indoor's 12, 14
    // and 17 px, at 0.8 of their sums).
    if (have_previous && !fast && options_.causal_fast_move_ramps && before_last_ &&
        is_fast_move_ramp(motion, typical_motion_px_, margin, options_)) {
        constexpr double kAligned = 0.9;
        const RigidTransform& before = *before_last_;
        const RigidTransform previous_step = compose(recent_.back(), inverse(before));
        const RigidTransform step = compose(raw_path, inverse(recent_.back()));
        const double together =
            std::hypot(previous_step.dx_px + step.dx_px, previous_step.dy_px + step.dy_px);
        if (together >= kAligned * (std::hypot(previous_step.dx_px, previous_step.dy_px) +
                                    std::hypot(step.dx_px, step.dy_px)))
            fast = fast_.back() || is_fast_move(corner_motion_px(before, raw_path, half_diagonal),
                                                typical_motion_px_, margin, options_);
    }
    if (have_previous && !fast) {
        // The typical motion: the median of the last 30 motions that were not fast.
        motions_.push_back(motion);
        while (motions_.size() > 30) motions_.pop_front();
        sorted_.assign(motions_.begin(), motions_.end());  // no allocation after the first 30
        std::nth_element(sorted_.begin(), sorted_.begin() + std::ptrdiff_t(sorted_.size() / 2),
                         sorted_.end());
        typical_motion_px_ = sorted_[sorted_.size() / 2];
    }
    before_last_.reset();
    if (have_previous) before_last_ = recent_.back();
    recent_.push_back(raw_path);
    fast_.push_back(fast);
    if (recent_.size() - next_ > std::size_t(lookahead_)) commit_next();
}

void CausalGimbal::drain() {
    while (next_ < recent_.size()) commit_next();
}

// The output of frame recent_[next_]: from the raw paths up to 3 sigma
// before it and the look-ahead frames after it.
void CausalGimbal::commit_next() {
    const RigidTransform raw_path = recent_[next_];
    if (fast_[next_]) {
        offset_ = last_correction_;
        recent_.erase(recent_.begin(), recent_.begin() + std::ptrdiff_t(next_));
        fast_.erase(fast_.begin(), fast_.begin() + std::ptrdiff_t(next_));
        next_ = 1;
        const RigidTransform out = within_budget(compose(offset_, raw_path), raw_path, budget_);
        last_correction_ = compose(out, inverse(raw_path));
        ready_.push_back(out);
        return;
    }

    const double sigma = std::max(0.5, options_.causal_sigma_frames);
    const std::size_t past = std::size_t(std::ceil(3.0 * sigma));
    while (next_ > past) {
        recent_.pop_front();
        fast_.pop_front();
        --next_;
    }
    // Weighted sums over the frames, newest first, at time t (frames after
    // the one to output, negative before it).
    double sw = 0, st = 0, stt = 0, sv[3] = {0, 0, 0}, stv[3] = {0, 0, 0};
    for (std::size_t k = recent_.size(); k-- > 0;) {
        const RigidTransform& r = recent_[k];
        const double t = double(k) - double(next_);
        const double w = std::exp(-(t * t) / (2.0 * sigma * sigma));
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
        // The line at t = 0 is mean - slope * t_mean; trend_share of the way
        // there. Along a pan the rest of the way is a lag that grows with the
        // pan's speed; once it would take more than causal_lag_margin_share
        // of the margin the share rises, so that the lag leaves the rest of
        // the margin to the shake. Without it the lag of a 3 px/frame pan
        // (50 px) parks the correction at the budget's edge, where the clamp
        // passes every shake through.
        double share = options_.causal_trend_share;
        const double full_lag = std::fabs(slope * t_mean);
        if (i < 2 && budget_.limited && options_.causal_lag_margin_share > 0) {
            const double allowed = options_.causal_lag_margin_share *
                                   (i == 0 ? budget_.margin_x_px : budget_.margin_y_px);
            if (full_lag * (1.0 - share) > allowed) share = 1.0 - allowed / full_lag;
        }
        out[i] = mean - share * slope * t_mean;
    }
    // The correction held through a fast move fades out, so the view
    // returns to the average's without a jump.
    const double keep = options_.causal_offset_fade_frames > 0
                            ? std::exp(-1.0 / options_.causal_offset_fade_frames)
                            : 0.0;
    offset_ = {offset_.dx_px * keep, offset_.dy_px * keep, offset_.angle_rad * keep};
    const RigidTransform result =
        within_budget(compose(offset_, {out[0], out[1], out[2]}), raw_path, budget_);
    last_correction_ = compose(result, inverse(raw_path));
    ready_.push_back(result);
    ++next_;
}

std::optional<RigidTransform> CausalGimbal::pop_smoothed() {
    if (ready_.empty()) return std::nullopt;
    const RigidTransform r = ready_.front();
    ready_.pop_front();
    return r;
}

}  // namespace disstab
