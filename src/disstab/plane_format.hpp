// How the planes of a frame format relate to the full-resolution frame the
// correction is expressed in, and what black is in each: what the element
// derives from its caps and the renderer warps with.
#pragma once

#include <opencv2/core.hpp>

namespace disstab {

/// Chroma planes of I420 are subsampled 2x2, NV12's UV plane too (as one
/// two-channel plane).
struct PlaneGeometry {
    int subsample_x = 1;
    int subsample_y = 1;
};

/// One plane of the frame format: its subsampling and what black is in it.
struct PlaneFormat {
    PlaneGeometry geometry;
    cv::Scalar border;
};

}  // namespace disstab
