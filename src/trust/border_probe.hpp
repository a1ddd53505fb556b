// Which motion is the camera's, asked of the frame's border (issue 12).
// A large object in front of the camera sits in the middle of the frame;
// the background the camera moves over shows all around the edges, even
// when it is nearly plain and gives an estimator few vectors. Every
// method's estimate is checked against the border: the previous frame,
// moved by the estimate, is phase-correlated with the current one on eight
// patches of a ring along the edges. If the patches agree with each other
// on a residual motion (the estimate followed something else), the border's
// motion replaces the estimate; if the ring has no say (flat, or the
// patches disagree), the estimate stands. Method-independent.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/rigid_transform.hpp"
#include "estimators/rigid_fit.hpp"

namespace disstab {

namespace border_probe_detail {
/// An 8-bit patch as float, less its mean: the same floats as
/// `grey.convertTo(out, CV_32F); out -= cv::mean(out)[0];` (out: CV_32F,
/// the patch's size, e.g. a view).
void zero_mean_float(const cv::Mat& grey, cv::Mat& out);
}  // namespace border_probe_detail

/// What the border said about an estimate.
struct BorderVerdict {
    bool has_say = false;      ///< enough patches agreed on one residual motion
    int agreeing = 0;          ///< patches within the tolerance of that residual
    int usable = 0;            ///< patches with texture and a peak (of those measured:
                               ///< the check stops when too few are left to have a say)
    RigidTransform residual;   ///< border motion after the estimate, analysis px
    double residual_px = 0.0;  ///< its size at the frame corners
};

class BorderProbe {
public:
    explicit BorderProbe(const BorderProbeOptions& options = {}) : options_(options) {}

    /// `motion` takes prev to curr (analysis pixels, about frame_centre);
    /// `blur_motion_px`: how far the frames moved (at the corners, analysis
    /// px), for the low-pass against their motion blur (0: none).
    BorderVerdict check(const cv::Mat& prev_grey, const cv::Mat& curr_grey,
                        const RigidTransform& motion, double blur_motion_px = 0.0);

private:
    /// A patch size's inputs to cv::phaseCorrelate, at its DFT size.
    struct PatchScratch {
        cv::Size size;   ///< the patch's
        cv::Mat window;  ///< its Hanning window, zero-padded
        cv::Mat a, b;    ///< the two patches, top-left, zeros around
        // correlate()'s scratch at this DFT size: kept with it, so that the
        // patches' two sizes, taken in turn, do not reallocate each other's.
        cv::Mat padded_a, padded_b, spectrum_a, spectrum_b, cross, raw_cross, surface, raw_surface;
    };
    PatchScratch& scratch(cv::Size size);
    struct Lowpass {
        cv::Size size;
        double sigma = 0;
        cv::Mat weights;  ///< CV_32F
    };
    const Lowpass& lowpass(cv::Size dft_size, double sigma);
    /// Shift of p.b relative to p.a (b(x) ~ a(x - s)) by the low-passed
    /// correlation, and the response of the whitened surface's peak
    /// (cv::phaseCorrelate's), 0..1.
    cv::Point2d correlate(PatchScratch& p, double sigma, double& response);

    BorderProbeOptions options_;
    std::vector<PatchScratch> scratch_;  ///< by patch size
    std::vector<Lowpass> lowpasses_;     ///< by DFT size and sigma
    cv::Mat warped_, valid_;             ///< one patch of the warped previous frame, its coverage
    Correspondences shifts_;
};

}  // namespace disstab
