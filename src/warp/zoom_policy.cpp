#include "warp/zoom_policy.hpp"

#include <algorithm>
#include <cmath>

namespace disstab {

// Output pixel q = c + d is corrected by q - c = z (R (p - c) + t), so its
// source is p - c = u R^-1 d - R^-1 t with u = 1/z. Covered means
// |p - c| <= e per axis (e: from the centre to the centres of the edge
// pixels). The preimage of the output frame is convex, so the four corners
// d = (+-e.x, +-e.y) decide; each axis of each corner is linear in u and
// bounds it from above. The largest u <= 1 that satisfies all is 1/z.
double covering_zoom(const RigidTransform& correction, cv::Size full_size, double max_zoom) {
    const double ex = (full_size.width - 1) * 0.5, ey = (full_size.height - 1) * 0.5;
    if (!(ex > 0 && ey > 0)) return 1.0;
    const double cs = std::cos(correction.angle_rad), sn = std::sin(correction.angle_rad);
    // R^-1 v = (c v.x + s v.y, -s v.x + c v.y)
    const double bx = -(cs * correction.dx_px + sn * correction.dy_px);
    const double by = -(-sn * correction.dx_px + cs * correction.dy_px);
    if (std::abs(bx) >= ex || std::abs(by) >= ey) return max_zoom;
    double u = 1.0;
    for (double sx : {-1.0, 1.0})
        for (double sy : {-1.0, 1.0}) {
            const double dx = sx * ex, dy = sy * ey;
            const double ax = cs * dx + sn * dy, ay = -sn * dx + cs * dy;
            for (const auto& [a, b, e] : {std::tuple{ax, bx, ex}, std::tuple{ay, by, ey}}) {
                if (a > 0) u = std::min(u, (e - b) / a);
                if (a < 0) u = std::min(u, (e + b) / -a);
            }
        }
    if (!(u > 0)) return max_zoom;
    return std::clamp(1.0 / u, 1.0, max_zoom);
}

ZoomPolicy::ZoomPolicy(const BorderOptions& options, const CorrectionLimits& limits)
    : options_(options), limits_(limits) {}

void ZoomPolicy::configure(const BorderOptions& o, const CorrectionLimits& l) {
    const BorderOptions& p = options_;
    const bool same =
        o.kind == p.kind && o.zoom_percent == p.zoom_percent &&
        o.zoom_speed_percent == p.zoom_speed_percent && o.max_zoom_percent == p.max_zoom_percent &&
        o.warmup_frames == p.warmup_frames && o.percentile == p.percentile &&
        o.hold_frames == p.hold_frames && o.warmup_speed_percent == p.warmup_speed_percent &&
        o.crop_budget == p.crop_budget && l.max_shift_x_px == limits_.max_shift_x_px &&
        l.max_shift_y_px == limits_.max_shift_y_px && l.max_angle_deg == limits_.max_angle_deg;
    options_ = o;
    limits_ = l;
    if (!same) reset();
}

void ZoomPolicy::reset() {
    zoom_ = 1.0;
    releasing_ = false;
    target_ = 1.0;
    frames_ = 0;
    history_.clear();
    recent_.clear();
}

double ZoomPolicy::max_zoom() const {
    const double percent = options_.kind == BorderKind::Crop || options_.zoom_percent <= 0
                               ? options_.max_zoom_percent
                               : std::min(options_.zoom_percent, options_.max_zoom_percent);
    return 1.0 + std::max(0.0, percent) / 100.0;
}

double ZoomPolicy::limits_zoom(cv::Size full) const {
    const double ax = limits_.max_shift_x_px, ay = limits_.max_shift_y_px;
    const double aa = rad_from_deg(limits_.max_angle_deg);
    double z = 1.0;
    for (double sx : {-1.0, 1.0})
        for (double sy : {-1.0, 1.0})
            for (double sa : {-1.0, 0.0, 1.0})
                z = std::max(z, covering_zoom({sx * ax, sy * ay, sa * aa}, full, max_zoom()));
    return z;
}

double ZoomPolicy::next(const ZoomedTransform& correction, cv::Size full) {
    if (options_.kind != BorderKind::Crop && options_.kind != BorderKind::AdaptiveZoom) return 1.0;
    if (full != size_) {
        reset();
        size_ = full;
    }
    const double cap = max_zoom();
    // The border zoom multiplies the correction's own zoom: what is needed
    // on top of it.
    const double own = correction.zoom > 0 ? correction.zoom : 1.0;
    const double needed =
        std::clamp(covering_zoom(correction.rigid, full, cap * own) / own, 1.0, cap);
    const int frame = frames_++;

    if (options_.kind == BorderKind::Crop) {
        if (options_.zoom_percent > 0)
            return zoom_ = std::min(cap, 1.0 + options_.zoom_percent / 100.0);
        // The smoothers keep every correction inside the budget, so its zoom
        // hides every border (src/plan/crop_budget.hpp).
        if (options_.crop_budget > 0)
            return zoom_ = std::min(cap, 1.0 / (1.0 - std::min(options_.crop_budget, 0.9)));
        if (limits_.max_shift_x_px >= 0 && limits_.max_shift_y_px >= 0 &&
            limits_.max_angle_deg >= 0) {
            if (frame == 0) zoom_ = std::clamp(limits_zoom(full), 1.0, cap);
            return zoom_;
        }
        if (frame < options_.warmup_frames) {
            history_.push_back(needed);
            std::vector<double> sorted = history_;
            std::sort(sorted.begin(), sorted.end());
            const double q = std::clamp(options_.percentile, 0.0, 1.0) * double(sorted.size() - 1);
            const std::size_t lo = std::size_t(std::floor(q)),
                              hi = std::min(sorted.size() - 1, lo + 1);
            const double percentile = sorted[lo] + (q - double(lo)) * (sorted[hi] - sorted[lo]);
            target_ = std::max(target_, percentile);
        }
        const double step = std::max(0.0, options_.warmup_speed_percent) / 100.0;
        zoom_ = std::min(target_, zoom_ + step);
        return zoom_;
    }

    // adaptive-zoom: in at full speed, out at half speed and only once the
    // target is kReleaseBand below the zoom (then all the way down to it),
    // so that the zoom does not breathe with every shake.
    recent_.push_back(needed);
    while (int(recent_.size()) > std::max(1, options_.hold_frames)) recent_.pop_front();
    target_ = *std::max_element(recent_.begin(), recent_.end());
    const double step = std::max(0.0, options_.zoom_speed_percent) / 100.0;
    if (target_ > zoom_) {
        releasing_ = false;
        zoom_ += std::min(step, target_ - zoom_);
    } else {
        if (target_ < zoom_ - kReleaseBand) releasing_ = true;
        if (releasing_) zoom_ -= std::min(kReleaseSpeed * step, zoom_ - target_);
        if (zoom_ <= target_) releasing_ = false;
    }
    zoom_ = std::clamp(zoom_, 1.0, cap);
    return zoom_;
}

}  // namespace disstab
