// tripod=true: no intended motion, so the plan is the raw path of the
// reference frame, held until the camera path takes a new reference (or
// restarts). Decides every frame at once: no latency.
#pragma once

#include <deque>

#include "disstab/path_planner.hpp"

namespace disstab {

class HeldPlan final : public PathPlanner {
public:
    int lookahead_frames() const override { return 0; }
    void push(const ZoomedTransform& raw_path, cv::Size /*size*/) override {
        if (!holding_) held_ = raw_path;
        holding_ = true;
        ready_.push_back(held_);
    }
    std::optional<ZoomedTransform> pop() override {
        if (ready_.empty()) return std::nullopt;
        const ZoomedTransform plan = ready_.front();
        ready_.pop_front();
        return plan;
    }
    void drain() override {}
    void reset() override {
        holding_ = false;
        ready_.clear();
    }
    void reference_changed() override { holding_ = false; }

private:
    ZoomedTransform held_;
    bool holding_ = false;
    std::deque<ZoomedTransform> ready_;
};

}  // namespace disstab
