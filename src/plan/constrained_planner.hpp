// smoother=planner: the output path planned as an optimisation inside the
// crop budget (window_plan.hpp), re-planned at every frame in the manner of
// model-predictive control: the plan covers the last past_frames frames, the
// frame to commit and the L frames of look-ahead; only the frame to commit
// is committed, and the plan is the
// warm start of the next one. Consecutive plans share all but one frame of
// data, so the path stays smooth across commits, as the outputs of a
// fixed-lag smoother do.
//
// The factory builds it for lookahead >= 10 only (below, the CausalGimbal
// with its look-ahead is steadier, causal_gimbal.hpp, factory.cpp). Planning
// beyond the known frames over a predicted straight line, at lookahead 0 or
// more, stayed far shakier than the gimbal and was taken out
// (docs/smoothing.md).
#pragma once

#include <array>
#include <deque>
#include <optional>

#include "disstab/config.hpp"
#include "disstab/trajectory_smoother.hpp"
#include "plan/crop_budget.hpp"
#include "plan/window_plan.hpp"

namespace disstab {

class ConstrainedPlanner final : public TrajectorySmoother {
public:
    /// crop_budget: fraction of the frame (CropBudget); <= 0: unlimited.
    /// scale_with_lookahead: options.acceleration_weight is for 15 frames of
    /// look-ahead and scales with it (constrained_planner.cpp).
    ConstrainedPlanner(const PlannerOptions& options, double crop_budget, int lookahead_frames,
                       bool scale_with_lookahead = true);

    int lookahead_frames() const override { return lookahead_; }
    void set_frame_size(cv::Size size) override;
    void push(const RigidTransform& raw_path) override;
    std::optional<RigidTransform> pop_smoothed() override;
    void drain() override;
    void reset() override;
    void retune(const StabilizerConfig& config) override;

private:
    void commit_first();
    void shift_warm_start(std::size_t count);

    bool scale_;
    PlannerOptions options_;
    double crop_budget_;
    int lookahead_;
    cv::Size size_;
    CropBudget budget_;
    std::deque<RigidTransform> pending_;  ///< pushed, not committed (oldest first)
    std::deque<RigidTransform> ready_;    ///< committed, not popped
    std::deque<RigidTransform> past_;     ///< raw paths of the last past_frames committed frames
    std::array<PathSolution, 3> warm_;
};

/// transform-input-mode=resmooth: the path of a whole recording, planned
/// frame by frame as above with the next options.recorded_horizon_frames of
/// the recording as the look-ahead (no latency: the future is in the file)
/// A receding horizon rather than one optimisation over
/// the whole clip: the active-set solver (path_qp.hpp) cycles on problems of
/// thousands of frames with many active bounds, and a frame's plan no longer
/// changes measurably with more than a few seconds of future.
std::vector<RigidTransform> plan_recorded_path(const std::vector<RigidTransform>& raw,
                                               const PlannerOptions& options, double crop_budget,
                                               cv::Size frame_size);

}  // namespace disstab
