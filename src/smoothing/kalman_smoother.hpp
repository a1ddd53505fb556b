// Trajectory smoothing by a constant-velocity Kalman filter, one per path
// component (x, y, angle), as in Rahmaniar (2021) section 3.4. With a
// look-ahead of L frames it becomes a fixed-lag smoother: the output for
// frame n is the Rauch-Tung-Striebel estimate given frames up to n + L.
#pragma once

#include <array>
#include <deque>
#include <optional>

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

#include "disstab/config.hpp"
#include "disstab/trajectory_smoother.hpp"

namespace disstab {

class KalmanSmoother final : public TrajectorySmoother {
public:
    explicit KalmanSmoother(const KalmanOptions& options, int lookahead_frames = 0);

    int lookahead_frames() const override { return lookahead_; }
    void push(const RigidTransform& raw_path) override;
    std::optional<RigidTransform> pop_smoothed() override;
    void drain() override { draining_ = true; }
    void reset() override;
    void retune(const StabilizerConfig& config) override;

private:
    void set_noise();
    void set_process_noise(int component, double q);

    // One forward step of one component, kept for the backward pass.
    struct Step {
        cv::Vec2d predicted, filtered;
        cv::Matx22d predicted_cov, filtered_cov;
    };

    KalmanOptions options_;
    int lookahead_;
    std::array<cv::KalmanFilter, 3> filters_;
    bool started_ = false;
    bool draining_ = false;
    std::deque<std::array<Step, 3>> steps_;    ///< frames not yet popped, oldest first
    std::array<double, 3> innovation_mean_{};  ///< EMA of the innovations, per component
    std::array<double, 3> innovation_abs_{};   ///< EMA of their magnitude
};

}  // namespace disstab
