#include "smoothing/kalman_smoother.hpp"

#include <cmath>
#include <stdexcept>

namespace disstab {

namespace {

cv::Vec2d vec(const cv::Mat& m) {
    return {m.at<double>(0), m.at<double>(1)};
}
cv::Matx22d mat(const cv::Mat& m) {
    return cv::Matx22d(m);
}

}  // namespace

// Each component is a position with a velocity, driven by white random
// acceleration (the "discrete white noise acceleration" model):
//   state s = [p, v],  s' = F s + G w,  F = [1 1; 0 1],  G = [1/2; 1],
//   w ~ N(0, q),  measurement z = p + n,  n ~ N(0, r).
// The constant-velocity model follows a constant pan with no steady-state
// lag, so the correction does not grow during a pan. The filter's response
// depends only on q/r, so the angle (in radians) can share the pixel values
// of q and r without being rescaled.
KalmanSmoother::KalmanSmoother(const KalmanOptions& options, int lookahead_frames)
    : options_(options), lookahead_(lookahead_frames) {
    if (lookahead_ < 0) throw std::invalid_argument("look-ahead must not be negative");
    for (auto& kf : filters_) {
        kf.init(2, 1, 0, CV_64F);
        kf.transitionMatrix = (cv::Mat_<double>(2, 2) << 1, 1, 0, 1);
        kf.measurementMatrix = (cv::Mat_<double>(1, 2) << 1, 0);
    }
    set_noise();
}

void KalmanSmoother::set_noise() {
    if (!(options_.process_noise > 0) || !(options_.measurement_noise > 0))
        throw std::invalid_argument("Kalman noise variances must be positive");
    for (int c = 0; c < 3; ++c) set_process_noise(c, options_.process_noise);
    for (auto& kf : filters_)
        kf.measurementNoiseCov = (cv::Mat_<double>(1, 1) << options_.measurement_noise);
}

void KalmanSmoother::set_process_noise(int component, double q) {
    filters_[component].processNoiseCov = (cv::Mat_<double>(2, 2) << q / 4, q / 2, q / 2, q);
}

void KalmanSmoother::retune(const StabilizerConfig& config) {
    options_ = config.kalman;
    set_noise();
}

void KalmanSmoother::reset() {
    started_ = false;
    innovation_mean_ = {};
    innovation_abs_ = {};
    draining_ = false;
    steps_.clear();
}

void KalmanSmoother::push(const RigidTransform& raw_path) {
    const double z[3] = {raw_path.dx_px, raw_path.dy_px, raw_path.angle_rad};
    std::array<Step, 3> step;
    for (int i = 0; i < 3; ++i) {
        cv::KalmanFilter& kf = filters_[i];
        if (!started_) {
            // Start on the first measurement at rest, as uncertain as one measurement.
            kf.statePost = (cv::Mat_<double>(2, 1) << z[i], 0.0);
            kf.errorCovPost = (cv::Mat_<double>(2, 2) << options_.measurement_noise, 0, 0,
                               options_.process_noise);
            step[i].predicted = step[i].filtered = vec(kf.statePost);
            step[i].predicted_cov = step[i].filtered_cov = mat(kf.errorCovPost);
            continue;
        }
        // Manoeuvre detection: shake makes the innovations alternate in sign,
        // an intended move makes them pile up on one side. The ratio of the
        // running mean of the innovations to their running mean magnitude
        // (both exponential, weight 0.3) measures that one-sidedness whatever
        // the size of the shake: about 0.4 for shake alone, 1 when every
        // innovation has the same sign. Past the threshold the filter may
        // accelerate into the move.
        if (options_.adaptive) {
            const double one_sided =
                innovation_abs_[i] > 0 ? std::fabs(innovation_mean_[i]) / innovation_abs_[i] : 0.0;
            set_process_noise(i, one_sided > options_.adaptive_threshold
                                     ? options_.process_noise * options_.adaptive_boost
                                     : options_.process_noise);
        }
        kf.predict();
        step[i].predicted = vec(kf.statePre);
        step[i].predicted_cov = mat(kf.errorCovPre);
        const double innovation = z[i] - step[i].predicted[0];
        innovation_mean_[i] = 0.7 * innovation_mean_[i] + 0.3 * innovation;
        innovation_abs_[i] = 0.7 * innovation_abs_[i] + 0.3 * std::fabs(innovation);
        kf.correct((cv::Mat_<double>(1, 1) << z[i]));
        step[i].filtered = vec(kf.statePost);
        step[i].filtered_cov = mat(kf.errorCovPost);
    }
    started_ = true;
    draining_ = false;
    steps_.push_back(step);
}

std::optional<RigidTransform> KalmanSmoother::pop_smoothed() {
    if (steps_.empty()) return std::nullopt;
    if (!draining_ && int(steps_.size()) <= lookahead_) return std::nullopt;
    // Rauch-Tung-Striebel backward pass from the newest frame to the oldest:
    //   C_k = P_k|k F' P_k+1|k^-1,  x_k|n = x_k|k + C_k (x_k+1|n - x_k+1|k).
    // With no look-ahead the newest frame is the oldest and this is the
    // plain filter output.
    const cv::Matx22d f(1, 1, 0, 1);
    double out[3];
    for (int c = 0; c < 3; ++c) {
        cv::Vec2d smoothed = steps_.back()[c].filtered;
        for (int k = int(steps_.size()) - 2; k >= 0; --k) {
            const Step& now = steps_[std::size_t(k)][c];
            const Step& next = steps_[std::size_t(k) + 1][c];
            const cv::Matx22d gain = now.filtered_cov * f.t() * next.predicted_cov.inv();
            smoothed = now.filtered + gain * (smoothed - next.predicted);
        }
        out[c] = smoothed[0];
    }
    steps_.pop_front();
    return RigidTransform{out[0], out[1], out[2]};
}

}  // namespace disstab
