#include "warp/frame_renderer.hpp"

#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace disstab {

EdgeMode edge_mode(BorderKind kind) {
    switch (kind) {
        case BorderKind::Replicate:
            return EdgeMode::Replicate;
        case BorderKind::Reflect:
            return EdgeMode::Reflect;
        default:
            return EdgeMode::Constant;
    }
}

namespace {

bool nearly_identity(const ZoomedTransform& t) {
    return std::abs(t.rigid.dx_px) < 1e-6 && std::abs(t.rigid.dy_px) < 1e-6 &&
           std::abs(t.rigid.angle_rad) < 1e-9 && std::abs(t.zoom - 1.0) < 1e-9;
}

}  // namespace

void FrameRenderer::reset() {
    previous_.clear();
    have_previous_ = false;
}

void FrameRenderer::render(const Compensator& compensator, BorderKind border,
                           const FrameResult& result, const std::vector<cv::Mat>& in,
                           std::vector<cv::Mat>& out, cv::Size full_size,
                           const std::vector<PlaneFormat>& planes) {
    if (in.size() != planes.size() || out.size() != planes.size())
        throw std::invalid_argument("render: planes and their description differ in number");
    const bool fill = border == BorderKind::FillPrevious;
    if (!fill && have_previous_) reset();

    const ZoomedTransform view = compose(result.applied(), result.raw_view());
    bool usable = fill && have_previous_ && result.analysed && previous_size_ == full_size &&
                  previous_.size() == planes.size();
    for (std::size_t p = 0; usable && p < planes.size(); ++p)
        usable = previous_[p].size() == out[p].size() && previous_[p].type() == out[p].type();

    // With a previous output to fill from, the frame is warped with its edge
    // replicated: the output pixels whose source lies within half a pixel
    // outside the frame count as covered (coverage_mask rounds), and a
    // constant border would blend them with black, a dark seam between the
    // frame and the mosaic.
    const WarpRequest warp{result.applied(), usable ? EdgeMode::Replicate : edge_mode(border)};
    for (std::size_t p = 0; p < planes.size(); ++p)
        compensator.warp(in[p], out[p], warp, full_size, planes[p].geometry, planes[p].border);
    if (!fill) return;

    if (usable && !warp.transform.is_identity()) {
        // previous output -> this output
        const ZoomedTransform change = compose(view, inverse(previous_view_));
        for (std::size_t p = 0; p < planes.size(); ++p) {
            coverage_mask(warp.transform, full_size, planes[p].geometry, out[p].size(), mask_);
            cv::bitwise_not(mask_, mask_);  // 255: no source
            if (cv::countNonZero(mask_) == 0) continue;
            if (nearly_identity(change)) {
                previous_[p].copyTo(out[p], mask_);
                continue;
            }
            // Where the previous output has no source either (the view
            // moved towards the uncovered side), its edge, not black.
            warped_.create(out[p].size(), out[p].type());
            compensator.warp(previous_[p], warped_, WarpRequest{change, EdgeMode::Replicate},
                             full_size, planes[p].geometry, planes[p].border);
            warped_.copyTo(out[p], mask_);
        }
    }
    previous_.resize(planes.size());
    for (std::size_t p = 0; p < planes.size(); ++p) out[p].copyTo(previous_[p]);
    previous_view_ = view;
    previous_size_ = full_size;
    have_previous_ = true;
}

}  // namespace disstab
