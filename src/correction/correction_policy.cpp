#include "disstab/correction_policy.hpp"

#include "trust/correction_easing.hpp"
#include "warp/correction_limits.hpp"

namespace disstab {

namespace {

bool is_zoom_border(BorderKind kind) {
    return kind == BorderKind::Crop || kind == BorderKind::AdaptiveZoom;
}

}  // namespace

void CorrectionPolicy::configure(const StabilizerConfig& config) {
    limits_ = config.limits;
    border_ = config.border.kind;
    zoom_policy_.configure(config.border, config.limits);
}

void CorrectionPolicy::decide(FrameResult& r) {
    // Composing with the inverse would leave rounding residue of 1e-16 where
    // the planner kept the path (smoother=none).
    const bool unchanged =
        r.smoothed_path.dx_px == r.raw_path.dx_px && r.smoothed_path.dy_px == r.raw_path.dy_px &&
        r.smoothed_path.angle_rad == r.raw_path.angle_rad && r.smoothed_zoom == r.raw_zoom;
    const ZoomedTransform c =
        unchanged ? ZoomedTransform{} : compose(r.smoothed_view(), inverse(r.raw_view()));
    r.correction = eased(c.rigid, r.correction_gain);
    r.zoom = c.zoom;
    r.limited = limit_correction(r.correction, limits_);
    r.zoom *= zoom_policy_.next(r.applied(), r.size);
}

void CorrectionPolicy::replay(FrameResult& r, double file_zoom) {
    r.limited = limit_correction(r.correction, limits_);
    r.zoom = is_zoom_border(border_) ? zoom_policy_.next({r.correction, 1.0}, r.size) : file_zoom;
}

}  // namespace disstab
