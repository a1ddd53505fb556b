// The one place where configuration kinds become objects: the stages a
// Stabilizer is built from.
#pragma once

#include <functional>
#include <memory>

#include "disstab/camera_path.hpp"
#include "disstab/compensator.hpp"
#include "disstab/config.hpp"
#include "disstab/estimate_check.hpp"
#include "disstab/motion_estimator.hpp"
#include "disstab/path_planner.hpp"
#include "disstab/trajectory_smoother.hpp"

namespace disstab {

/// What a configuration builds, in the order the data flows (the correction
/// policy and the renderer have no kinds: the Stabilizer owns them).
struct Stages {
    std::unique_ptr<MotionEstimator> estimator;  ///< motion source (unless transform-input)
    std::unique_ptr<EstimateCheck> check;        ///< which motion is the camera's, how sure
    std::unique_ptr<CameraPath> camera_path;
    std::unique_ptr<PathPlanner> planner;
    std::unique_ptr<Compensator> compensator;  ///< the renderer's warp
};

/// Builds the stages for a configuration; a Stabilizer calls it at
/// construction and at every rebuild. Tests pass their own (a scripted
/// estimator, say) and take the rest from make_stages().
using StageFactory = std::function<Stages(const StabilizerConfig&)>;

Stages make_stages(const StabilizerConfig& config);

std::unique_ptr<MotionEstimator> make_estimator(const StabilizerConfig& config);
std::unique_ptr<EstimateCheck> make_estimate_check(const StabilizerConfig& config);
std::unique_ptr<CameraPath> make_camera_path(const StabilizerConfig& config);
std::unique_ptr<TrajectorySmoother> make_smoother(const StabilizerConfig& config);
std::unique_ptr<PathPlanner> make_planner(const StabilizerConfig& config);
std::unique_ptr<Compensator> make_compensator(const StabilizerConfig& config);

}  // namespace disstab
