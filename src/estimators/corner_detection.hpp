// Corner detection shared by the corner trackers (method=harris,
// method=anisotropy): the structure tensor of an image's gradients, the
// local maxima of a corner response, and the greedy thinning that keeps the
// strongest corners at least a distance apart (the selection of Shi and
// Tomasi, "Good features to track", CVPR 1994, as cv::goodFeaturesToTrack
// does it). Each method keeps its own gradient operator, tensor window and
// response: Harris and Stephens' det - k trace^2, or the anisotropy
// estimator's energy times (1 - coherence).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace disstab {

/// The entries of the structure tensor [jxx jxy; jxy jyy], CV_32F.
struct StructureTensor {
    cv::Mat jxx, jyy, jxy;
};

/// How the products of the gradients are averaged into the tensor.
struct TensorWindow {
    enum class Kind { Gaussian, Box };
    Kind kind = Kind::Gaussian;
    double size = 1.5;  ///< Gaussian: sigma, px; box: side, px (odd)
};

/// The structure tensor of the gradients gx, gy (CV_32F, one size): their
/// products, each averaged over `window`.
void structure_tensor(const cv::Mat& gx, const cv::Mat& gy, const TensorWindow& window,
                      StructureTensor& out);

struct CornerCandidate {
    float response = 0;
    cv::Point position;
};

/// The pixels of `response` (CV_32F) at least border_px from its edges that
/// are the largest of their 3x3 neighbourhood and at least min_response,
/// strongest first; ties in raster order, so that the order is deterministic.
/// `dilated` is scratch.
void local_maxima(const cv::Mat& response, int border_px, float min_response, cv::Mat& dilated,
                  std::vector<CornerCandidate>& out);

/// At most max_corners of `candidates`, taken in order, each kept unless a
/// kept one lies closer than min_distance_px (greedy, on a grid of cells
/// that side: only the 3x3 cells around a candidate can hold one too
/// close). `size`: of the image the positions are in.
void thin_by_distance(const std::vector<CornerCandidate>& candidates, cv::Size size,
                      int min_distance_px, int max_corners, std::vector<cv::Point>& out);

}  // namespace disstab
