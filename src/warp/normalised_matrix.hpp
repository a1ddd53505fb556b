// A correction in the coordinates GstVideoAffineTransformationMeta uses, so
// the element can describe what it did to each frame without the core
// knowing about GStreamer.
#pragma once

#include <array>

#include <opencv2/core.hpp>

#include "disstab/rigid_transform.hpp"

namespace disstab {

/// The 4x4 column-major matrix (element (row r, column c) at [4 c + r])
/// mapping a point of the input frame to where `t` puts it in the output,
/// both in normalised coordinates: x = (px + 0.5) / width,
/// y = 1 - (py + 0.5) / height (0..1 over the frame, y up, the frame centre
/// at (0.5, 0.5)), z untouched, w = 1. Pixel coordinates px, py have pixel
/// centres at integers and y down, as everywhere in disstab.
std::array<double, 16> normalised_matrix(const ZoomedTransform& t, cv::Size size);

}  // namespace disstab
