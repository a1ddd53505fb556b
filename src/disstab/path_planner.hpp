// Stage 3 of the core, the planner: the path the output should follow, from
// the camera's raw path, possibly some frames later. Smoothing planners wrap
// a TrajectorySmoother (src/disstab/trajectory_smoother.hpp: add a new
// smoother there and in the factory); tripod is a planner that holds.
#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab {

class PathPlanner {
public:
    virtual ~PathPlanner() = default;

    /// Frames held back before pop() returns the plan of a pushed frame.
    virtual int lookahead_frames() const = 0;

    /// The raw path of the newest frame (its zoom: motion-model=similarity)
    /// and the frame's full-resolution size.
    virtual void push(const ZoomedTransform& raw_path, cv::Size size) = 0;

    /// The planned path of the oldest pushed frame not yet popped, once it
    /// is known; frames come out in push order.
    virtual std::optional<ZoomedTransform> pop() = 0;

    /// End of stream: make every pushed frame poppable.
    virtual void drain() = 0;

    /// Forget the path (discontinuity, flush, caps change).
    virtual void reset() = 0;

    /// The camera path took a new reference frame (compensation=reference,
    /// tripod); called before the push of that frame.
    virtual void reference_changed() {}

    /// Adopt tuning values that need no reset (needs_rebuild()).
    virtual void retune(const StabilizerConfig& /*config*/) {}
};

}  // namespace disstab
