// The planner of every smoother: the rigid path through a TrajectorySmoother
// and, under motion-model=similarity, the zoom through a ZoomSmoother.
#pragma once

#include <deque>
#include <memory>

#include "disstab/path_planner.hpp"
#include "disstab/trajectory_smoother.hpp"
#include "plan/zoom_smoother.hpp"

namespace disstab {

class SmoothedPlan final : public PathPlanner {
public:
    /// zoom: nullptr when the path has no zoom of its own (the planned zoom
    /// is then the raw one).
    SmoothedPlan(std::unique_ptr<TrajectorySmoother> rigid, std::unique_ptr<ZoomSmoother> zoom);

    int lookahead_frames() const override { return rigid_->lookahead_frames(); }
    void push(const ZoomedTransform& raw_path, cv::Size size) override;
    std::optional<ZoomedTransform> pop() override;
    void drain() override;
    void reset() override;
    void retune(const StabilizerConfig& config) override;

private:
    struct Pushed {
        double raw_zoom;
        cv::Size size;
    };
    std::unique_ptr<TrajectorySmoother> rigid_;
    std::unique_ptr<ZoomSmoother> zoom_;
    std::deque<Pushed> pushed_;  ///< not yet popped
};

}  // namespace disstab
