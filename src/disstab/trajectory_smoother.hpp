// Interface of every trajectory smoother: the raw accumulated camera path in,
// the path the output should follow out, possibly some frames later.
#pragma once

#include <optional>

#include "disstab/config.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab {

class TrajectorySmoother {
public:
    virtual ~TrajectorySmoother() = default;

    /// The size of the frames whose paths are pushed next. Planners that keep
    /// the correction inside a crop budget (a fraction of the frame) need it
    /// in pixels; the others ignore it. Called before every push (cheap when
    /// the size is the same).
    virtual void set_frame_size(cv::Size /*size*/) {}

    /// Frames held back before pop_smoothed() returns the path of a pushed
    /// frame; 0 for a causal smoother.
    virtual int lookahead_frames() const = 0;

    /// The raw path of the newest frame: the accumulated inter-frame motion
    /// from the first frame after the last reset() to this one.
    virtual void push(const RigidTransform& raw_path) = 0;

    /// The smoothed path of the oldest pushed frame not yet popped, once it
    /// is known; frames come out in push order.
    virtual std::optional<RigidTransform> pop_smoothed() = 0;

    /// End of stream: make every pushed frame poppable.
    virtual void drain() = 0;

    /// Forget the path (discontinuity, flush, caps change).
    virtual void reset() = 0;

    /// Adopt tuning values (noise levels) that need no reset; structural
    /// changes rebuild the smoother instead (needs_rebuild()).
    virtual void retune(const StabilizerConfig& /*config*/) {}
};

}  // namespace disstab
