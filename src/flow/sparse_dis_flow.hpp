// DIS optical flow evaluated only where it is read: the patch inverse search
// of Kroeger, Timofte, Dai and Van Gool, "Fast Optical Flow using Dense
// Inverse Search", ECCV 2016, with the settings of OpenCV's ultrafast preset
// (patch 8 px, stride 4 px, 12 gradient-descent iterations in two passes,
// spatial propagation, patch mean normalisation, the previous pair's flow as
// temporal candidates), but with a sparse densification: the dense flow of a
// level is computed only at the pixels the next level's patch centres read,
// and at the finest level only around the requested points and the next
// pair's temporal candidates (OpenCV takes those from the whole flow it
// returned; here they are computed at the end of a pair, where they will be
// read). Its arithmetic is OpenCV's, operation for operation, so that the
// flow is cv::DISOpticalFlow's bit for bit (tests/core/estimators/
// test_sparse_dis_flow.cpp; the kmeans estimator reacts visibly to
// differences of a thousandth of a pixel). cv::DISOpticalFlow
// densifies every pixel of every level and upsamples the result to the
// frame, although method=kmeans reads it on an 8-pixel grid
// (docs/performance.md, issue 14).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace disstab {

struct SparseDisOptions {
    int finest_level = 1;             ///< pyramid level of the last search (0: full resolution)
    int iterations = 12;              ///< gradient-descent iterations per patch, over the passes
    int passes = 2;                   ///< forward and backward sweeps per level
    int stripes = 8;                  ///< spatial propagation stays inside a stripe of patch rows
    bool temporal_candidates = true;  ///< try the previous pair's flow at each patch
    /// Gauss-Newton step as a share of OpenCV's: its gradients are unnormalised
    /// Sobel (8x the derivative), which makes its step an eighth of the
    /// Gauss-Newton one; 1 keeps OpenCV's.
    float step_scale = 1.0f;
};

class SparseDisFlow {
public:
    explicit SparseDisFlow(const SparseDisOptions& options = {});

    /// Flow from prev to curr (prev(p) ~ curr(p + flow)) at the integer pixel
    /// positions `points` of the frame, as cv::DISOpticalFlow's upsampled
    /// dense flow would have it there. Both frames CV_8UC1, one size. A frame
    /// too small for one patch at the finest level gives NaN flows.
    void calc(const cv::Mat& prev, const cv::Mat& curr, const std::vector<cv::Point>& points,
              std::vector<cv::Point2f>& flows);

    /// Forgets the previous pair (its flow, the temporal candidates, and its
    /// pyramid).
    void reset();

private:
    /// cv::resize's bilinear coordinates along one axis, per destination
    /// sample (src/flow/sparse_dis_flow.cpp).
    struct ResizeAxis {
        int src = 0, dst = 0;
        std::vector<int> i, i1;  ///< source samples (i1: the second row, vertical only)
        std::vector<float> f;    ///< the weight of the second
        void build(int src_size, int dst_size, bool horizontal);

    private:
        bool horizontal_ = false;
    };
    struct Level {
        int w = 0, h = 0, ws = 0, hs = 0;
        cv::Mat i0f, gx, gy;     ///< prev as float, its Sobel gradients (CV_32F)
        cv::Mat gx16, gy16;      ///< the gradients as cv::spatialGradient gives them
        cv::Mat gx16t, gy16t;    ///< ... transposed (the tensor's sums of eight rows at once)
        std::vector<float> aux;  ///< the tensor's horizontal sums
        cv::Mat i1f;             ///< curr as float, with a replicated border
        std::vector<float> txx, tyy, txy, tx, ty;  ///< per patch: gradient sums
        std::vector<float> ux, uy;                 ///< per patch: the flow
        ResizeAxis up_x, up_y;                     ///< the coarser level's flow resized to this one
        ResizeAxis cand_x, cand_y;                 ///< the frame's flow resized to this level
    };

    void build_pyramids(const cv::Mat& prev, const cv::Mat& curr, int levels);
    void prepare_level(int level);
    void init_level(int level);
    void search_level(int level);
    cv::Point2f dense_at(const Level& l, int x, int y) const;
    cv::Point2f upsampled(const Level& coarse, const Level& fine, int x, int y) const;
    /// The finest level's dense flow at a pixel, each pixel computed once a pair.
    cv::Point2f finest_dense(int x, int y);
    /// The flow cv::DISOpticalFlow would return at a pixel of the frame.
    cv::Point2f frame_flow(int x, int y);
    void make_temporal_candidates();

    SparseDisOptions options_;
    int finest_ = 1, coarsest_ = 1;
    cv::Size frame_;
    std::vector<cv::Mat> prev_pyr_, curr_pyr_;  ///< CV_8U, index = level (from finest_)
    cv::Mat last_curr_;                         ///< the previous pair's curr, to reuse its pyramid
    std::vector<Level> levels_;
    std::vector<cv::Point2f> memo_;      ///< finest_dense's values ...
    std::vector<std::uint32_t> stamps_;  ///< ... valid where stamps_ == stamp_
    std::uint32_t stamp_ = 0;
    // The temporal candidates for the next pair, per level and patch: this
    // pair's flow as OpenCV hands it back, resized to the level.
    std::vector<std::vector<float>> cand_x_, cand_y_;
    cv::Size cand_frame_;
    ResizeAxis frame_x_, frame_y_;  ///< the finest level's flow resized to the frame
};

}  // namespace disstab
