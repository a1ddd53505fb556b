// Renders an output frame from an input frame and its FrameResult: every
// plane warped by the applied correction and zoom, the border policy's edge
// mode, and for border=fill-previous the mosaic of earlier outputs.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "disstab/compensator.hpp"
#include "disstab/config.hpp"
#include "disstab/frame_result.hpp"
#include "disstab/plane_format.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab {

/// The edge mode a border kind warps with (crop and adaptive-zoom zoom the
/// border out of sight; what little shows is constant, like fill-previous
/// before it has a previous frame).
EdgeMode edge_mode(BorderKind kind);

/// border=fill-previous keeps the previous output, so the renderer is
/// stateful; for the other kinds it is a loop over the planes.
///
/// Fill-previous: pixels of the new output without a source pixel
/// (coverage_mask()) are taken from the previous output, warped by the
/// change of the view between the two outputs, V_n V_{n-1}^-1 with
/// V = applied correction o raw path: the transform from the first frame of
/// the path to the output, so static content lines up even while the
/// smoothed path pans (for a still smoothed path, the same output
/// coordinates). Where the previous output has no source either, its edge
/// pixels are replicated (and the frame itself is warped with its edge
/// replicated, so no pixel is blended with black). A restarted path
/// (FrameResult::analysed false), a new frame size or format drops the
/// previous output: until the next frame the uncovered pixels are black.
/// Areas uncovered for a long time are resampled every frame and soften.
class FrameRenderer {
public:
    /// in and out: the planes of one frame (distinct buffers; out may be
    /// views into the output buffer), described by `planes`.
    void render(const Compensator& compensator, BorderKind border, const FrameResult& result,
                const std::vector<cv::Mat>& in, std::vector<cv::Mat>& out, cv::Size full_size,
                const std::vector<PlaneFormat>& planes);

    void reset();

private:
    std::vector<cv::Mat> previous_;
    ZoomedTransform previous_view_;
    cv::Size previous_size_;
    bool have_previous_ = false;
    cv::Mat mask_, warped_;
};

}  // namespace disstab
