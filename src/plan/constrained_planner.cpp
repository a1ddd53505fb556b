#include "plan/constrained_planner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace disstab {

namespace {

// acceleration_weight (and acceleration_huber_px) are for 15 frames of
// look-ahead. A longer look-ahead affords a longer cut-off (as the centred
// Gaussian of sigma L it is measured against does), so above 15 frames the
// weight is scaled by (L / 15)^3 (L at most 30; a Whittaker smoother's
// cut-off period grows as the weight's fourth root). The Huber threshold is
// divided by that factor to the power 0.75, so the cost of turning into a
// pan (weight x threshold x the turn, in the linear part of the penalty)
// grows only as the factor^0.25: a longer look-ahead smooths shake more
// without rounding a pan start much more. (Power 1, the same turn cost at
// every look-ahead, followed pans best but left 0.53 px on handheld-walk at
// 30 frames against 0.40; power 0.5 the reverse, docs/smoothing.md.) Real
// handheld footage wants heavy smoothing, a pan start a sharp turn: the
// weights at 15 frames (2e4, 0.0083) keep the pan start as sharp as 1e4 and
// 0.014 did once the plan re-plans 60 past frames (pan 0.62 px on the true
// paths against 0.61, seed mean), and leave less shake on the ten shared
// real clips (docs/smoothing.md). Below 15 frames the weights of 15 are
// kept: scaled down, the short plans were shakier than the causal gimbal.
PlannerOptions for_lookahead(PlannerOptions o, int lookahead) {
    const double l = std::clamp(double(lookahead), 15.0, 30.0) / 15.0;
    const double scale = l * l * l;
    o.acceleration_weight *= scale;
    o.acceleration_huber_px /= std::pow(scale, 0.75);
    return o;
}

}  // namespace

ConstrainedPlanner::ConstrainedPlanner(const PlannerOptions& options, double crop_budget,
                                       int lookahead_frames, bool scale_with_lookahead)
    : scale_(scale_with_lookahead),
      options_(scale_ ? for_lookahead(options, lookahead_frames) : options),
      crop_budget_(crop_budget),
      lookahead_(lookahead_frames) {
    if (lookahead_ < 0) throw std::invalid_argument("look-ahead must not be negative");
    if (!(options_.follow_weight > 0))
        throw std::invalid_argument("planner follow weight must be positive");
}

void ConstrainedPlanner::set_frame_size(cv::Size size) {
    if (size == size_) return;
    size_ = size;
    budget_ = CropBudget::for_frame(crop_budget_, size_);
}

void ConstrainedPlanner::retune(const StabilizerConfig& config) {
    options_ = scale_ ? for_lookahead(config.planner, lookahead_) : config.planner;
    crop_budget_ = config.border.crop_budget;
    budget_ = CropBudget::for_frame(crop_budget_, size_);
}

void ConstrainedPlanner::reset() {
    pending_.clear();
    ready_.clear();
    past_.clear();
    warm_ = {};
}

void ConstrainedPlanner::push(const RigidTransform& raw_path) {
    pending_.push_back(raw_path);
    if (int(pending_.size()) > lookahead_) commit_first();
}

// Drop the first `count` frames of every warm-start plan: the next window
// starts that much later.
void ConstrainedPlanner::shift_warm_start(std::size_t count) {
    for (auto& w : warm_) {
        w.path.erase(w.path.begin(),
                     w.path.begin() + std::ptrdiff_t(std::min(count, w.path.size())));
        w.multiplier.erase(
            w.multiplier.begin(),
            w.multiplier.begin() + std::ptrdiff_t(std::min(count, w.multiplier.size())));
    }
}

// The plan covers the recent past (re-estimated, not re-committed: it lets
// the plan use what the past raw path shows, as a fixed-lag smoother does),
// the frame to commit and the look-ahead. The
// committed outputs are not fed back as a fixed boundary: a re-estimate of a
// past frame differs a little from what was committed, and tying later
// plans to the committed value turned that difference into a kink that came
// back, larger, each time the frame left the window.
void ConstrainedPlanner::commit_first() {
    std::vector<RigidTransform> raw(past_.begin(), past_.end());
    raw.insert(raw.end(), pending_.begin(), pending_.end());
    const std::vector<RigidTransform> plan = plan_window(raw, options_, budget_, &warm_);
    const RigidTransform committed = plan[past_.size()];
    ready_.push_back(committed);
    past_.push_back(pending_.front());
    pending_.pop_front();
    if (int(past_.size()) > std::max(0, options_.past_frames)) {
        past_.pop_front();
        shift_warm_start(1);
    }
}

// End of stream: the frames still held get the plan over what is known, all
// committed at once (there is no future to wait for).
void ConstrainedPlanner::drain() {
    if (pending_.empty()) return;
    std::vector<RigidTransform> raw(past_.begin(), past_.end());
    raw.insert(raw.end(), pending_.begin(), pending_.end());
    const std::vector<RigidTransform> plan = plan_window(raw, options_, budget_, &warm_);
    for (std::size_t k = past_.size(); k < plan.size(); ++k) {
        ready_.push_back(plan[k]);
        past_.push_back(pending_.front());
        pending_.pop_front();
    }
    while (int(past_.size()) > std::max(0, options_.past_frames)) past_.pop_front();
    warm_ = {};
}

std::optional<RigidTransform> ConstrainedPlanner::pop_smoothed() {
    if (ready_.empty()) return std::nullopt;
    const RigidTransform r = ready_.front();
    ready_.pop_front();
    return r;
}

std::vector<RigidTransform> plan_recorded_path(const std::vector<RigidTransform>& raw,
                                               const PlannerOptions& options, double crop_budget,
                                               cv::Size frame_size) {
    // The weights of 30 frames of look-ahead (the steadiest measured), with
    // the longer horizon of the file.
    const PlannerOptions o = for_lookahead(options, 30);
    ConstrainedPlanner planner(o, crop_budget, std::max(1, options.recorded_horizon_frames), false);
    planner.set_frame_size(frame_size);
    std::vector<RigidTransform> out;
    out.reserve(raw.size());
    for (const RigidTransform& r : raw) {
        planner.push(r);
        while (auto p = planner.pop_smoothed()) out.push_back(*p);
    }
    planner.drain();
    while (auto p = planner.pop_smoothed()) out.push_back(*p);
    return out;
}

}  // namespace disstab
