// method=anisotropy: corners as points of strong gradient with no dominant
// direction, matched in a 41x41 window with mutual consent; translation from
// the median vector, rotation from the angles of the vectors about the best
// of five pivots.
//
// After "Digital Image Stabilization of Video" (Mu, Boonmee, Zhao, Zhang; the
// course deck). The anisotropy measure is the coherence of the structure
// tensor (Bigun and Granlund 1987; Kass and Witkin 1987); strong energy times
// low coherence is 4 det/trace, Forstner's interest operator (Forstner and
// Gulch 1987). Ours, and marked where it is done: the form of the per-frame
// normalisation (zero mean, unit standard deviation), the robust spread in
// the pivot choice, and a Tukey rigid fit started from the deck's estimate.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/motion_estimator.hpp"
#include "estimators/corner_detection.hpp"
#include "estimators/rigid_fit.hpp"

namespace disstab {

class AnisotropyEstimator final : public MotionEstimator {
public:
    explicit AnisotropyEstimator(const AnisotropyOptions& options);

    MotionEstimate estimate(const cv::Mat& prev_grey, const cv::Mat& curr_grey) override;

    /// Corners found in the last previous frame (analysis pixels), strongest
    /// first: for tests and diagnostics.
    const std::vector<cv::Point>& corners() const { return corners_; }
    /// The motion of the deck's rule alone (median translation, pivot
    /// angle) in the last estimate, before the robust refinement.
    const RigidTransform& deck_motion() const { return deck_motion_; }
    /// Index of the pivot the last rotation was measured about: 0 the frame
    /// centre, 1..4 the points one third into the frame; -1 none.
    int last_pivot() const { return last_pivot_; }

private:
    /// Zero mean, unit standard deviation, CV_32F; false for a flat frame.
    bool normalise(const cv::Mat& grey, cv::Mat& out) const;
    void detect_corners(const cv::Mat& norm);
    /// Mutual-consent matches of corners_ into vectors_: each corner searched
    /// in a window centred on it moved by `offset`, and matched back in one
    /// centred on the match moved back by it.
    void match(const cv::Mat& norm_prev, const cv::Mat& norm_curr, cv::Point offset = {});
    /// The median U and the median V of vectors_.
    cv::Point2d median_flow() const;
    /// The deck's estimate from vectors_: median translation, pivot angle.
    RigidTransform median_and_pivot(cv::Size size);

    AnisotropyOptions options_;
    // Image buffers reused between frames.
    cv::Mat norm_prev_, norm_curr_, gx_, gy_, cornerness_, dilated_;
    StructureTensor tensor_;
    std::vector<CornerCandidate> candidates_;
    std::vector<cv::Point> corners_;
    Correspondences vectors_, first_vectors_;
    RigidTransform deck_motion_;
    int last_pivot_ = -1;
};

}  // namespace disstab
