// method=phase: phase correlation. The normalised cross-power spectrum of
// two Hanning-windowed images transforms back to a peak at their relative
// translation. A grid of tiles (4x4) gives local translations at the tile
// centres, and a robust rigid fit on those the rotation and translation;
// the whole frame's peak gives a translation alone when fewer than
// min_tiles tiles agree (or the frame is too small for tiles). After "Digital Image Stabilization
// of Video", Mu, Boonmee, Zhao and Zhang (course deck), with these changes:
//
// - Not cv::phaseCorrelate itself (OpenCV 4.6): its sub-pixel step, a 5x5
//   weighted centroid on the raw peak, is biased towards the integer peak
//   by up to 0.2 px (measured on the synthetic scene at 320x240: true 3.40
//   -> 3.23, true -0.50 -> -0.68), 0.4 px at full resolution; and given a
//   window it multiplies its inputs in place when their size is already
//   DFT-optimal. The same computation done here with cv::dft low-passes the
//   normalised spectrum (peak_sigma) so that the peak is a Gaussian of
//   ~1 px, located by a 3-point Gaussian fit (<= 0.015 px measured), and
//   keeps the previous frame's spectra: each frame is converted to float and
//   transformed once, not twice.
// - Two passes: the tiles are fitted again on the current frame with the
//   first pass's motion undone, because rotation smears the tile peaks and
//   large shifts cut their overlap; after a large motion the second pass
//   low-passes the spectrum further, below the frequencies its motion blur
//   scrambles.
// - With tiles, the whole-frame correlation is computed only when it is
//   needed (the fallback): it would cost as much as all the tiles for no
//   accuracy, and a large object near the centre, where the window weighs
//   most, can own its peak.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/motion_estimator.hpp"
#include "estimators/rigid_fit.hpp"

namespace disstab {

class PhaseCorrelationEstimator final : public MotionEstimator {
public:
    explicit PhaseCorrelationEstimator(const PhaseCorrelationOptions& options);

    MotionEstimate estimate(const cv::Mat& prev_grey, const cv::Mat& curr_grey) override;

    /// Forget the previous frame's spectra.
    void reset() override;

private:
    /// Everything that depends on a region's size only, built once.
    struct Window {
        cv::Size size;          ///< the region correlated
        cv::Size dft_size;      ///< zero-padded to a size cv::dft is fast at
        cv::Mat hanning;        ///< CV_32F, size
        cv::Mat lowpass;        ///< CV_32F, dft_size: weights of the normalised spectrum
        double ideal_peak = 1;  ///< peak of two identical regions: response 1
    };

    /// What one frame contributes: computed once per frame, kept as the
    /// next call's previous frame (keyed by an exact copy of the frame).
    struct FrameSpectra {
        cv::Mat global;                   ///< CV_32FC2 spectrum of the whole frame ...
        bool has_global = false;          ///< ... if computed (with tiles: only when needed)
        std::vector<cv::Mat> tiles;       ///< per tile, when rotation is fitted
        std::vector<double> tile_stddev;  ///< grey levels, of the 8-bit tile
        double mean = 0, stddev = 0;      ///< grey levels, of the whole frame
    };

    struct Peak {
        cv::Point2d shift_px;  ///< curr(x) ~ prev(x - shift)
        double response = 0;   ///< peak height, 0..1 (1: identical content)
    };

    struct TileFit {
        bool ok = false;
        RigidTransform motion;
        int support = 0;      ///< tiles agreeing with the motion
        int textured = 0;     ///< tiles not flat in either frame
        double strength = 0;  ///< median response of the agreeing tiles
    };

    /// The motion from prev_ to curr_, analysed from these frames.
    MotionEstimate measure(const cv::Mat& prev_grey, const cv::Mat& curr_grey);
    /// Tile correlations of prev_ with these spectra of the current frame,
    /// and the rigid fit to them.
    TileFit fit_tiles(const std::vector<cv::Mat>& curr_tiles,
                      const std::vector<double>& curr_stddev, const cv::Point2d& centre,
                      const Window& window);
    /// The tile window of the second pass: tile_window_, or one whose
    /// low-pass is narrowed for the motion blur of a large motion.
    const Window& second_pass_window(const RigidTransform& motion, double corner_px);
    /// The first pass's tiles failed and the whole frame's peak is
    /// `translation`: the tiles fitted with it undone (the motion composed
    /// back), or no fit where the shift is small (see the .cpp).
    TileFit recentred_on_global(const cv::Mat& curr_grey, const RigidTransform& translation,
                                const cv::Point2d& centre);
    /// The tiles of the current frame with `m` undone (warped by it),
    /// fitted against the previous frame's with `window`; m composed back
    /// onto the fit's motion.
    TileFit fit_with_motion_undone(const cv::Mat& curr_grey, const RigidTransform& m,
                                   const cv::Point2d& centre, const Window& window);
    void layout(cv::Size size);
    static void make_window(cv::Size size, double sigma, Window& w);
    void analyse(const cv::Mat& grey, FrameSpectra& out);
    void global_spectrum(const cv::Mat& grey_float, FrameSpectra& out);
    void analyse_tiles(const cv::Mat& grey, const cv::Mat& grey_float,
                       std::vector<cv::Mat>& spectra, std::vector<double>& stddevs);
    /// Spectrum of (region - mean) x Hanning, zero-padded to w.dft_size. The
    /// mean is removed first: a windowed constant is the window's own
    /// spectrum, which does not move with the content and pulls the peak
    /// towards zero shift.
    void spectrum(const cv::Mat& region_float, double mean, const Window& w, cv::Mat& out);
    Peak correlate(const cv::Mat& prev_spectrum, const cv::Mat& curr_spectrum, const Window& w);
    bool is_cached(const cv::Mat& grey) const;

    PhaseCorrelationOptions options_;
    cv::Size layout_size_;
    Window global_window_, tile_window_;
    Window blur_window_;      ///< second_pass_window's, for blur_sigma_
    double blur_sigma_ = -1;  ///< cycles/px
    std::vector<cv::Rect> tiles_;
    FrameSpectra prev_, curr_;
    bool prev_valid_ = false;  ///< prev_ holds the spectra of cached_grey_
    cv::Mat cached_grey_;      ///< the last current frame, to recognise it as the next previous
    cv::Mat float_;            // scratch, reused between frames
    cv::Mat compensated_;      // current frame with the first pass undone
    std::vector<cv::Mat> compensated_tiles_;
    std::vector<double> compensated_stddev_, responses_;
    std::vector<Peak> peaks_;  // per tile
    Correspondences correspondences_;
};

}  // namespace disstab
