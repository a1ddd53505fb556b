// method=block: block matching. The previous frame is cut into 16x16 blocks;
// each textured block is searched for in the current frame over
// -15..15 px by the mean squared error (MSE) criterion, its best integer
// match refined to sub-pixel by a parabola through the MSE at +-1; the
// global motion starts from the median of the block vectors and is a robust
// rigid fit on block centres and their matches weighted by match quality
// (the deck's weighted MSE). After "Digital Image Stabilization of Video", Mu, Boonmee,
// Zhao and Zhang (course deck), with the changes described below and in
// block_matching_estimator.cpp.
//
// The search is coarse to fine (range/2 on a half-resolution level, then
// +-2 at analysis resolution, then a descent to the local minimum), not an
// exhaustive 31x31 search: a fraction of its cost (docs/performance.md),
// which at most max_blocks blocks keep the same at any analysis size, for
// the same motion on textured content (a test checks it);
// coarse_to_fine=false keeps the exhaustive search for comparison. A frame
// whose motion is beyond the range (a good share of the blocks' minima on
// its edge: extreme shake) is searched again over twice the range. Flat blocks are not searched; blocks
// whose match sits on the edge of the range (motion beyond it) or whose
// MSE is flat along one axis (an edge: the aperture problem) are dropped.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/motion_estimator.hpp"
#include "estimators/rigid_fit.hpp"

namespace disstab {

class BlockMatchingEstimator final : public MotionEstimator {
public:
    explicit BlockMatchingEstimator(const BlockMatchingOptions& options);

    MotionEstimate estimate(const cv::Mat& prev_grey, const cv::Mat& curr_grey) override;

private:
    /// One matched block: where it moved, and how well it matched.
    struct Match {
        cv::Point2d centre_px;  ///< block centre in the previous frame
        cv::Point2d motion_px;  ///< sub-pixel displacement into the current frame
        double weight = 0.0;    ///< in the final fit: the better the match, the larger
    };

    /// Block origins of a grid with at most max_blocks blocks whose whole
    /// search window lies inside a frame of this size.
    void layout_blocks(cv::Size size);
    /// Match the block at origin (x, y) of grey-level variance `variance`;
    /// false when it has no usable match (edge only, best match at the edge
    /// of the search range).
    /// `cache` holds the (2 range + 1)^2 SSDs of the block (one per thread:
    /// the blocks are matched in parallel, each on its own).
    /// Per block: flat (not searched), beyond the search range, matched, or
    /// too weak a minimum (an edge, or texture under min_texture).
    enum : char { kFlat = 0, kBeyondRange = 1, kMatched = 2, kTooWeak = 3 };
    /// `range_px`: displacements -range..range (clipped to the frame).
    char match_block(const cv::Mat& prev, const cv::Mat& curr, int x, int y, double variance,
                     double min_texture, int range_px, Match& match, std::vector<int>& cache) const;
    /// Every block flatter than min_variance skipped, the others matched
    /// over -range_px..range_px; returns the number not flat.
    int match_blocks(const cv::Mat& prev, const cv::Mat& curr, double min_variance,
                     double min_texture, int range_px);

    BlockMatchingOptions options_;
    int block_px_ = 16, range_px_ = 15;
    cv::Size layout_size_;
    std::vector<cv::Point> origins_;
    cv::Mat prev_coarse_, curr_coarse_;  // reused between frames: no per-frame allocation
    std::vector<Match> matches_, block_match_;
    std::vector<char> block_state_;  // per origin: kFlat ... kTooWeak
    int clear_minima_ = 0;           // matched or beyond the range: texture the fixed gates pass
    int beyond_range_ = 0;           // of which beyond the range
    Correspondences correspondences_;
};

}  // namespace disstab
