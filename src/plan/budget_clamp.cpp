#include "plan/budget_clamp.hpp"

namespace disstab {

BudgetClamp::BudgetClamp(std::unique_ptr<TrajectorySmoother> inner, double crop_budget)
    : inner_(std::move(inner)), crop_budget_(crop_budget) {}

void BudgetClamp::set_frame_size(cv::Size size) {
    inner_->set_frame_size(size);
    if (size == size_) return;
    size_ = size;
    budget_ = CropBudget::for_frame(crop_budget_, size_);
}

void BudgetClamp::retune(const StabilizerConfig& config) {
    inner_->retune(config);
    crop_budget_ = config.border.crop_budget;
    budget_ = CropBudget::for_frame(crop_budget_, size_);
}

void BudgetClamp::reset() {
    inner_->reset();
    raw_.clear();
}

void BudgetClamp::push(const RigidTransform& raw_path) {
    raw_.push_back(raw_path);
    inner_->push(raw_path);
}

std::optional<RigidTransform> BudgetClamp::pop_smoothed() {
    std::optional<RigidTransform> s = inner_->pop_smoothed();
    if (!s || raw_.empty()) return s;
    const RigidTransform raw = raw_.front();
    raw_.pop_front();
    return within_budget(*s, raw, budget_);
}

}  // namespace disstab
