#include "plan/smoothed_plan.hpp"

namespace disstab {

SmoothedPlan::SmoothedPlan(std::unique_ptr<TrajectorySmoother> rigid,
                           std::unique_ptr<ZoomSmoother> zoom)
    : rigid_(std::move(rigid)), zoom_(std::move(zoom)) {}

void SmoothedPlan::push(const ZoomedTransform& raw_path, cv::Size size) {
    rigid_->set_frame_size(size);  // the crop budget is a fraction of it
    rigid_->push(raw_path.rigid);
    if (zoom_) zoom_->push(raw_path.zoom, size);
    pushed_.push_back({raw_path.zoom, size});
}

std::optional<ZoomedTransform> SmoothedPlan::pop() {
    if (pushed_.empty()) return std::nullopt;
    const std::optional<RigidTransform> rigid = rigid_->pop_smoothed();
    if (!rigid) return std::nullopt;
    const Pushed frame = pushed_.front();
    pushed_.pop_front();
    ZoomedTransform plan{*rigid, frame.raw_zoom};
    if (zoom_) {
        if (const std::optional<double> z = zoom_->pop(frame.size)) plan.zoom = *z;
    }
    return plan;
}

void SmoothedPlan::drain() {
    rigid_->drain();
    if (zoom_) zoom_->drain();
}

void SmoothedPlan::reset() {
    rigid_->reset();
    if (zoom_) zoom_->reset();
    pushed_.clear();
}

void SmoothedPlan::retune(const StabilizerConfig& config) {
    rigid_->retune(config);
    if (zoom_) zoom_->retune(config);
}

}  // namespace disstab
