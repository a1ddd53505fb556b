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
#include "util/split_complex_dft.hpp"

namespace disstab {

namespace border_probe_detail {
/// An 8-bit patch as float, less its mean: the same floats as
/// `grey.convertTo(out, CV_32F); out -= cv::mean(out)[0];` (out: CV_32F,
/// the patch's size, e.g. a view).
void zero_mean_float(const cv::Mat& grey, cv::Mat& out);
/// What cv::phaseCorrelate(a, b, window, &response) returns, from the
/// whitened correlation surface of b * conj(a) (windowed patches, CV_32F,
/// scaled by 1 / (rows cols)).
cv::Point2d whitened_peak_shift(const cv::Mat& raw_surface, double& response);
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
        // correlate()'s transform and cross-power spectra at this DFT size,
        // kept with it (the patches' two sizes are taken in turn).
        std::optional<SplitComplexDft2D> dft;
        std::vector<float> cross_re, cross_im;
    };
    PatchScratch& scratch(cv::Size size);
    struct Lowpass {
        cv::Size size;
        double sigma = 0;
        /// CV_32F, transposed as SplitComplexDft2D's spectrum: the weight
        /// of (ky, kx) at row kx, column ky
        cv::Mat weights_t;
    };
    const Lowpass& lowpass(cv::Size dft_size, double sigma);
    /// Shift of p.b relative to p.a (b(x) ~ a(x - s)) by the low-passed
    /// correlation, and the response of the whitened surface's peak, 0..1;
    /// without the low-pass, cv::phaseCorrelate's shift and response (from
    /// the same transforms).
    cv::Point2d correlate(PatchScratch& p, bool low_pass, double sigma, double& response);

    BorderProbeOptions options_;
    std::vector<PatchScratch> scratch_;  ///< by patch size
    std::vector<Lowpass> lowpasses_;     ///< by DFT size and sigma
    cv::Mat warped_, valid_;             ///< one patch of the warped previous frame, its coverage
    std::vector<float> mirror_re_, mirror_im_;  ///< correlate(): a spectrum column, k -> -k
    std::vector<float> no_weights_;             ///< correlate() without the low-pass
    Correspondences shifts_;
};

}  // namespace disstab
