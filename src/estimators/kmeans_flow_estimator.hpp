// method=kmeans: dense optical flow, clustered, the dominant cluster taken as
// the camera's motion. After Rahmaniar, Wang and Lin, "Online Digital Image
// Stabilization for an Unmanned Aerial Vehicle (UAV)", J. Robot. Control
// 2(4), 2021, with the changes described in docs/methods.md.
#pragma once

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

#include "disstab/config.hpp"
#include "disstab/motion_estimator.hpp"
#include "estimators/rigid_fit.hpp"
#include "flow/sparse_dis_flow.hpp"

namespace disstab {

class KMeansFlowEstimator final : public MotionEstimator {
public:
    explicit KMeansFlowEstimator(const KMeansFlowOptions& options);

    MotionEstimate estimate(const cv::Mat& prev_grey, const cv::Mat& curr_grey) override;
    /// Forgets the previous pair's flow, DIS's starting point for the next pair.
    void reset() override;

private:
    void make_dis();
    void sample_flow(const cv::Mat& prev_grey, const cv::Mat& curr_grey);
    /// Members of the winning cluster; `start` receives its motion, the
    /// starting point of the final fit.
    std::vector<int> largest_cluster(const RigidTransform& global, const cv::Point2d& centre,
                                     RigidTransform& start);

    double aligned_similarity(const cv::Mat& prev, const cv::Mat& curr,
                              const RigidTransform& motion, const cv::Point2d& centre) const;
    RigidTransform refine_with_lk(const cv::Mat& prev, const cv::Mat& curr,
                                  const RigidTransform& motion, const std::vector<int>& members,
                                  const cv::Point2d& centre);

    KMeansFlowOptions options_;
    std::vector<cv::Point2f> lk_prev_, lk_next_;
    std::vector<uchar> lk_status_;
    std::vector<float> lk_error_;
    Correspondences lk_tracks_;
    cv::Ptr<cv::DISOpticalFlow> dis_;  ///< flow=dis and dis-fine only
    cv::Size dis_size_;                ///< the frame size dis_ last ran on
    SparseDisFlow sparse_dis_;         ///< flow=dis-sparse only
    std::vector<cv::Point> sparse_points_;
    std::vector<cv::Point2f> sparse_flows_;
    cv::Mat flow_, texture_;           // reused between frames: no per-frame allocation
    std::vector<float> grid_texture_;  // sample_flow: each grid point's min eigenvalue
    Correspondences samples_;
    cv::Mat compensated_, gap_data_, labels_;
    std::vector<int> inliers_;  // largest_cluster: the samples a cluster's motion explains
    int last_clusters_ = 0;
};

}  // namespace disstab
