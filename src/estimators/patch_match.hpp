// SSD patch matching with sub-pixel refinement, shared by the corner
// trackers (method=harris, method=anisotropy): a template from one frame
// searched for in a square window of the other by sum of squared
// differences, every position of the window (an exhaustive search), the
// integer minimum refined on each axis by the vertex of the parabola
// through the costs at -1, 0 and +1.
//
// The SSD is computed directly: exact integer sums for CV_8U images (SSE2
// where available, a plain loop otherwise), float sums of the squared
// differences for CV_32F ones (8-lane GCC vector types, cloned for AVX2 and
// the default target with the same lane arithmetic, so the same bits).
// cv::matchTemplate computed it through a correlation (sum I^2 - 2 sum I T
// + sum T^2, which rounds, even below 0), and at several times the cost for
// windows this small (docs/performance.md).
#pragma once

#include <opencv2/core.hpp>

namespace disstab {

struct PatchMatch {
    cv::Point2d position;  ///< matched template centre in the image, sub-pixel
    cv::Point at;          ///< the integer minimum, in the cost map
    double best_ssd = 0;   ///< the cost there
    bool ok = false;       ///< false: window too small, or minimum on its border
};

/// Where `templ` (odd side, centred on its middle pixel) fits `image` best
/// by SSD, for template centres within radius_px of `centre`: a
/// (2 radius_px + 1)^2 window, clipped to the image. Not ok when the
/// clipped window leaves fewer than 3x3 positions or the minimum is on the
/// border of what was searched (the true one may lie outside). The cost map
/// of the window is left in `ssd` (CV_32F), for checks of distinctiveness.
/// image and templ: both CV_8UC1 or both CV_32FC1. Of equal costs the first
/// in raster order is the minimum.
PatchMatch match_patch(const cv::Mat& image, const cv::Mat& templ, cv::Point centre, int radius_px,
                       cv::Mat& ssd);

/// The same search and the same result as match_patch (the same minimum,
/// the same costs, bit for bit), without the cost map: every position is
/// still tried, but a position's sum stops as soon as it exceeds the best
/// cost so far (row by row). `first_guess` (an image position of the
/// template centre, e.g. where the neighbouring corner went) is tried
/// first so that the bound is tight from the start; it only changes the
/// cost of the search, never its result.
PatchMatch match_patch_best(const cv::Mat& image, const cv::Mat& templ, cv::Point centre,
                            int radius_px, cv::Point first_guess);

}  // namespace disstab
