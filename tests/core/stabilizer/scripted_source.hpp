// A scripted motion source for the Stabilizer's queue and path logic: frame
// i is a flat 64x64 grey image of value i, and the estimator reads the two
// values back and reports the scripted camera motion between those frames,
// compose(path[j], path[i]^-1), with full confidence. Analysis at full size
// (scale 1, no cap), so its pixels are the frame's.
#pragma once

#include <cmath>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/factory.hpp"
#include "disstab/motion_estimator.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab::testing {

class ScriptedEstimator final : public MotionEstimator {
public:
    explicit ScriptedEstimator(std::vector<RigidTransform> path) : path_(std::move(path)) {}
    MotionEstimate estimate(const cv::Mat& prev, const cv::Mat& curr) override {
        const int i = prev.at<uchar>(0, 0), j = curr.at<uchar>(0, 0);
        MotionEstimate e;
        e.motion = compose(path_.at(std::size_t(j)), inverse(path_.at(std::size_t(i))));
        e.ok = true;
        e.confidence = 1.0;
        ++calls;
        return e;
    }
    int calls = 0;

private:
    std::vector<RigidTransform> path_;
};

inline StabilizerConfig scripted_config() {
    StabilizerConfig c;
    c.analysis_scale = 1.0;
    c.analysis_max_px = 0;
    c.threads = 1;
    return c;
}

/// The default stages with the scripted estimator as the motion source.
inline StageFactory scripted_stages(const std::vector<RigidTransform>& path) {
    return [path](const StabilizerConfig& config) {
        Stages s = make_stages(config);
        s.estimator = std::make_unique<ScriptedEstimator>(path);
        return s;
    };
}

inline cv::Mat frame(int i) {
    return cv::Mat(64, 64, CV_8UC1, cv::Scalar(i));
}

/// A wandering path: shifts of a few pixels and a fraction of a degree.
inline std::vector<RigidTransform> wander(int n) {
    std::vector<RigidTransform> p(static_cast<std::size_t>(n));
    for (int i = 1; i < n; ++i)
        p[std::size_t(i)] = {1.5 * std::sin(0.7 * i), 0.8 * std::cos(1.3 * i) - 0.8,
                             0.002 * std::sin(0.4 * i)};
    return p;
}

}  // namespace disstab::testing
