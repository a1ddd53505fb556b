// smoother=planner lookahead=0: the causal plan; with lookahead 1-9 the
// same plan whose averages also see the next L frames (weights
// exp(-t^2 / 2 sigma^2) on both sides), L frames late. Each component (x, y,
// angle) of the output path is a blend of two one-sided Gaussian estimates
// over the last 3 sigma raw frames (weights exp(-d^2 / 2 sigma^2), d frames
// back): the weighted mean, steady but trailing a pan by about 0.8 sigma
// frames, and the weighted straight-line fit evaluated at the current
// frame, which follows a pan with no lag but keeps more shake. The blend
// (trend_share of the line) buys back part of the lag; what is left is
// slow, and the true jitter (a +-15-frame high-pass) does not count slow
// deviations. Where the lag behind the line would take more than
// causal_lag_margin_share (0.75) of the budget's margin in x or y, the
// line's share rises until it does not (a pan's lag then stays off the
// budget's edge: pan 2.80 -> 2.51 px true jitter, uav-vibration's steady
// drift 0.26 -> 0.28, no other profile changes, seeds 1-8; on the ten real
// clips' raw paths the acceleration falls from 0.75 to 0.68 px/frame^2, the
// residual shake is unchanged at 4.6 px; 0.9 keeps uav-vibration at 0.26
// but leaves the element's pan at seed 1 above the input's, 2.87 px
// against 2.83, as it was before the rule: docs/smoothing.md). Every
// planned path is then moved into the crop budget (within_budget()): where
// the lag would still leave the budget the output follows its edge, the
// virtual gimbal hitting its stop.
//
// A fast move (a whip pan, a sudden yaw: a frame-to-frame corner motion
// over fast_move_factor times the median of the last 30 and over
// half the budget's margin) is let through with the previous frame's
// correction held, and the average restarts from it; the held correction
// then fades. No causal average can follow such a move: lagging, it hits
// the budget's edge and the view jumps by the whole margin against the
// intended one (whip-pan: 4.70 px true jitter, above the input's 2.88;
// with the rule 1.49, and no other profile changes, seeds 1-8). A move that
// builds up over two frames misses the test on both (a whip's 6 then 20 px
// against 6 x 3.4): the gimbal absorbed them into its correction, up to the
// budget's edge, and held that through the move, the view a whole margin
// behind the intended one until the hold faded (whip-pan at 8 of seeds
// 1-12: 3.3-3.9 px, the input's 3.1-3.5). So a motion that passes the
// ramp's test (fast_move.hpp) is fast after a fast one, and where it and the
// motion before it together pass the full test, both only where the two
// motions go the same way: whip-pan 1.3-1.9 px at all twelve seeds, no other
// profile changes.
//
// Measured on the true paths of every disstab-shake profile
// (docs/smoothing.md): sigma 30 frames and trend_share 0.3 beat vid.stab's
// two-pass true jitter by 1.36-1.71x on all but the pan profile, where no
// causal plan we tried gets near it (the velocity step at frame 30 can
// only be seen after it).
#pragma once

#include <deque>
#include <optional>
#include <vector>

#include "disstab/config.hpp"
#include "disstab/trajectory_smoother.hpp"
#include "plan/crop_budget.hpp"

namespace disstab {

class CausalGimbal final : public TrajectorySmoother {
public:
    /// crop_budget: fraction of the frame (CropBudget); <= 0: unlimited.
    /// lookahead_frames: frames after the output one that its averages
    /// also see (0: causal).
    CausalGimbal(const PlannerOptions& options, double crop_budget, int lookahead_frames = 0);

    int lookahead_frames() const override { return lookahead_; }
    void set_frame_size(cv::Size size) override;
    void push(const RigidTransform& raw_path) override;
    std::optional<RigidTransform> pop_smoothed() override;
    void drain() override;
    void reset() override;
    void retune(const StabilizerConfig& config) override;

private:
    void commit_next();

    PlannerOptions options_;
    double crop_budget_;
    cv::Size size_;
    CropBudget budget_;
    int lookahead_;
    /// raw paths: up to 3 sigma before the next frame to output, it, and the
    /// look-ahead after it (newest last); whether each came as a fast move
    std::deque<RigidTransform> recent_;
    std::deque<bool> fast_;
    /// the raw path of the frame before the newest (recent_ restarts at a fast move)
    std::optional<RigidTransform> before_last_;
    std::size_t next_ = 0;  ///< index in recent_ of the next frame to output
    std::deque<RigidTransform> ready_;
    RigidTransform offset_;           ///< correction held from a fast move, fading
    RigidTransform last_correction_;  ///< of the last output
    std::deque<double> motions_;      ///< the last frame-to-frame corner motions, px
    double typical_motion_px_ = 0.0;  ///< their median
    std::vector<double> sorted_;      ///< scratch for the median
};

}  // namespace disstab
