#include "smoothing/moving_average_smoother.hpp"

#include <algorithm>
#include <stdexcept>

namespace disstab {

MovingAverageSmoother::MovingAverageSmoother(int lookahead_frames) : lookahead_(lookahead_frames) {
    if (lookahead_ < 1)
        throw std::invalid_argument("moving average needs a look-ahead of at least 1");
}

void MovingAverageSmoother::reset() {
    path_.clear();
    first_ = 0;
    next_out_ = 0;
    draining_ = false;
}

void MovingAverageSmoother::push(const RigidTransform& raw_path) {
    path_.push_back(raw_path);
    draining_ = false;
}

std::optional<RigidTransform> MovingAverageSmoother::pop_smoothed() {
    const long end = first_ + long(path_.size());  // one past the newest frame
    const long i = next_out_;
    if (i >= end) return std::nullopt;
    if (!draining_ && i + lookahead_ >= end) return std::nullopt;
    // Near the start and, when draining, near the end the window shrinks
    // symmetrically, so the average stays centred on frame i: a constant pan
    // is then reproduced exactly instead of being pulled towards one side.
    const long radius = std::min<long>({lookahead_, i - first_, end - 1 - i});
    RigidTransform sum;
    for (long j = i - radius; j <= i + radius; ++j) {
        const RigidTransform& p = path_[std::size_t(j - first_)];
        sum.dx_px += p.dx_px;
        sum.dy_px += p.dy_px;
        sum.angle_rad += p.angle_rad;
    }
    const double n = double(2 * radius + 1);
    ++next_out_;
    // Keep the L frames before the next output: its window needs them.
    while (first_ < next_out_ - lookahead_) {
        path_.pop_front();
        ++first_;
    }
    return RigidTransform{sum.dx_px / n, sum.dy_px / n, sum.angle_rad / n};
}

}  // namespace disstab
