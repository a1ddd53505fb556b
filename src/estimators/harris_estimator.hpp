// method=harris: Harris corners of the previous frame, tracked into the
// current one by SSD patch matching, a similarity fitted to the tracks.
//
// After the feature-based method of "Digital Image Stabilization of Video"
// (Mu, Boonmee, Zhao, Zhang; the course deck): Harris and Stephens, "A
// combined corner and edge detector", Alvey Vision Conference 1988, for the
// detector; block matching by sum of squared differences for the tracks.
// What is ours (coarse-to-fine tracking, SSD ratio and forward-backward
// checks, the similarity fit and how it is started) is marked where it is
// done.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/motion_estimator.hpp"
#include "estimators/corner_detection.hpp"
#include "estimators/rigid_fit.hpp"

namespace disstab {

class HarrisEstimator final : public MotionEstimator {
public:
    explicit HarrisEstimator(const HarrisOptions& options);

    MotionEstimate estimate(const cv::Mat& prev_grey, const cv::Mat& curr_grey) override;

    /// Corners found in the last previous frame (analysis pixels), strongest
    /// first: for tests and diagnostics.
    const std::vector<cv::Point>& corners() const { return corners_; }

private:
    /// The strongest corners of `grey`, at least min_distance_px apart.
    void detect_corners(const cv::Mat& grey, int max_corners, int min_distance_px,
                        std::vector<cv::Point>& out);
    /// SSD tracks of `corners` from prev to curr, corner i searched within
    /// radius_px of predicted[i] (empty: where it was). Tracks go to `out`
    /// in the pixels of the level times `scale`.
    void track(const cv::Mat& prev, const cv::Mat& curr, const std::vector<cv::Point>& corners,
               const std::vector<cv::Point2d>& predicted, int radius_px, double scale,
               Correspondences& out);

    HarrisOptions options_;
    // Image buffers reused between frames.
    cv::Mat gx_, gy_, response_, dilated_;
    StructureTensor tensor_;
    std::vector<CornerCandidate> candidates_;
    cv::Mat coarse_prev_, coarse_curr_, scratch_, ssd_;
    std::vector<cv::Point> corners_, coarse_corners_;
    std::vector<cv::Point2d> predicted_;
    Correspondences tracks_, coarse_tracks_;
};

}  // namespace disstab
