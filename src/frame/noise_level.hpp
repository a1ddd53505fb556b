// The sensor noise of an analysis frame, as a standard deviation in grey
// levels: what a texture gate compares a frame's texture against when the
// frame has little texture of its own (sky, snow, a plain wall).
#pragma once

#include <opencv2/core.hpp>

namespace disstab {

/// Immerkær's fast noise estimate (J. Immerkær, "Fast Noise Variance
/// Estimation", Computer Vision and Image Understanding 64(2), 1996): the
/// mean absolute response to the 3x3 difference of two Laplacians, which
/// cancels smooth image structure and passes white noise, scaled to a
/// Gaussian's sigma. `grey` is CV_8UC1, at least 3x3 (else 0). Texture
/// raises the figure, so it is an upper bound on a textured frame and close
/// to the noise on a weakly textured one, where it is used.
double noise_sigma_grey(const cv::Mat& grey);

}  // namespace disstab
