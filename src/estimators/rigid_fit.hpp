// Rigid (rotation + translation) fits to point correspondences, shared by
// every estimator that produces correspondences.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "disstab/rigid_transform.hpp"

namespace disstab {

/// Correspondences: point p_i of the previous frame moved by flow_i.
struct Correspondences {
    std::vector<cv::Point2d> points;
    std::vector<cv::Point2d> flows;

    std::size_t size() const { return points.size(); }
    void clear() {
        points.clear();
        flows.clear();
    }
};

/// Weighted least-squares rigid transform about `centre` mapping p_i to
/// p_i + flow_i (closed form: 2-D Procrustes without scale). `weights`
/// empty means all ones; indices empty means all correspondences.
RigidTransform fit_rigid_least_squares(const Correspondences& c, const cv::Point2d& centre,
                                       const std::vector<double>& weights = {},
                                       const std::vector<int>& indices = {});

/// Iteratively reweighted fit with Tukey's biweight, starting from
/// `initial`: robust to the minority of correspondences on moving objects.
/// The scale of the residuals comes from their median absolute value, with
/// a floor so that a perfect fit does not reject sub-pixel noise and a
/// ceiling so that two populations a few pixels apart (background and a
/// large object) are not averaged into one motion.
RigidTransform fit_rigid_robust(const Correspondences& c, const cv::Point2d& centre,
                                const RigidTransform& initial, const std::vector<int>& indices = {},
                                int iterations = 5, double min_scale_px = 0.25,
                                double max_scale_px = 1e9);

/// Residual |p + flow - T(p)| of correspondence i.
double rigid_residual(const Correspondences& c, int i, const RigidTransform& t,
                      const cv::Point2d& centre);

/// A rigid transform about a centre with the cosine and sine of its angle
/// computed once: apply(t, p, centre) and rigid_residual() over thousands
/// of points without a sin and cos per point (callgrind: 2-3 M
/// instructions per kmeans frame). The arithmetic is apply()'s, so the
/// values are the same to the bit.
class RigidMapping {
public:
    RigidMapping(const RigidTransform& t, const cv::Point2d& centre);
    /// apply(t, p, centre)
    cv::Point2d operator()(const cv::Point2d& p) const {
        const cv::Point2d d = p - centre_;
        return {cs_ * d.x - sn_ * d.y + centre_.x + t_.dx_px,
                sn_ * d.x + cs_ * d.y + centre_.y + t_.dy_px};
    }
    /// rigid_residual(c, i, t, centre)
    double residual(const Correspondences& c, int i) const;

private:
    RigidTransform t_;
    cv::Point2d centre_;
    double cs_, sn_;
};

/// Median of a copy of values (empty: 0).
double median_of(std::vector<double> values);

}  // namespace disstab
