// The crop budget for the smoothers that do not plan (kalman,
// moving-average): each smoothed path they give is moved into the budget
// (within_budget()) before it is used. A clamp, not a plan: where the
// smoother strays past the margin the output follows the edge of the budget
// and turns there abruptly; smoother=planner eases into it instead.
#pragma once

#include <deque>
#include <memory>

#include "disstab/trajectory_smoother.hpp"
#include "plan/crop_budget.hpp"

namespace disstab {

class BudgetClamp final : public TrajectorySmoother {
public:
    BudgetClamp(std::unique_ptr<TrajectorySmoother> inner, double crop_budget);

    int lookahead_frames() const override { return inner_->lookahead_frames(); }
    void set_frame_size(cv::Size size) override;
    void push(const RigidTransform& raw_path) override;
    std::optional<RigidTransform> pop_smoothed() override;
    void drain() override { inner_->drain(); }
    void reset() override;
    void retune(const StabilizerConfig& config) override;

    const TrajectorySmoother& inner() const { return *inner_; }

private:
    std::unique_ptr<TrajectorySmoother> inner_;
    double crop_budget_;
    cv::Size size_;
    CropBudget budget_;
    std::deque<RigidTransform> raw_;  ///< raw paths of the frames not yet popped
};

}  // namespace disstab
