// method=phase, after "Digital Image Stabilization of Video", Mu, Boonmee,
// Zhao and Zhang (course deck): phase correlation of a grid of tiles for the
// rotation (and translation), of the whole frame for a translation alone.
#include "estimators/phase_correlation_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "util/correlation_peak.hpp"
#include "util/parallel_for.hpp"
#include "util/spectral_lowpass.hpp"

namespace disstab {

PhaseCorrelationEstimator::PhaseCorrelationEstimator(const PhaseCorrelationOptions& options)
    : options_(options) {}

void PhaseCorrelationEstimator::reset() {
    prev_valid_ = false;
    cached_grey_.release();
}

void PhaseCorrelationEstimator::make_window(cv::Size size, double sigma, Window& w) {
    w.size = size;
    w.dft_size = {cv::getOptimalDFTSize(size.width), cv::getOptimalDFTSize(size.height)};
    cv::createHanningWindow(w.hanning, size, CV_32F);
    // Weights of the normalised cross-power spectrum: a Gaussian in
    // frequency, so the correlation peak is a Gaussian of 1 / (2 pi sigma) px.
    w.lowpass = gaussian_spectrum_lowpass(w.dft_size, sigma);
    // Identical content has a normalised spectrum of all ones: its peak is
    // the mean weight (cv::idft with DFT_SCALE).
    w.ideal_peak = std::max(1e-12, cv::mean(w.lowpass)[0]);
}

void PhaseCorrelationEstimator::layout(cv::Size size) {
    layout_size_ = size;
    prev_valid_ = false;
    make_window(size, options_.peak_sigma, global_window_);
    tiles_.clear();
    const int tx = std::clamp(options_.tiles_x, 1, 16), ty = std::clamp(options_.tiles_y, 1, 16);
    const cv::Size cell(size.width / tx, size.height / ty);
    // Large analysis frames: tiles shrink about their cell centres, which
    // keeps the lever arm for the rotation and bounds the cost.
    const int max_tile = std::max(16, options_.max_tile_px);
    const cv::Size tile(std::min(cell.width, max_tile), std::min(cell.height, max_tile));
    // A tile must hold the shift and some texture around it; smaller tiles
    // would give peaks too weak and too wide to be worth fitting.
    if (tile.width >= 16 && tile.height >= 16) {
        const int x0 = (size.width - tx * cell.width) / 2 + (cell.width - tile.width) / 2;
        const int y0 = (size.height - ty * cell.height) / 2 + (cell.height - tile.height) / 2;
        for (int j = 0; j < ty; ++j)
            for (int i = 0; i < tx; ++i)
                tiles_.emplace_back(x0 + i * cell.width, y0 + j * cell.height, tile.width,
                                    tile.height);
        make_window(tile, options_.peak_sigma, tile_window_);
    }
}

void PhaseCorrelationEstimator::spectrum(const cv::Mat& region_float, double mean, const Window& w,
                                         cv::Mat& out) {
    // Scratch per thread: the tiles are transformed in parallel.
    thread_local cv::Mat padded_;
    padded_.create(w.dft_size, CV_32F);
    padded_.setTo(0);
    const float m = float(mean);
    for (int y = 0; y < w.size.height; ++y) {
        const float* src = region_float.ptr<float>(y);
        const float* win = w.hanning.ptr<float>(y);
        float* dst = padded_.ptr<float>(y);
        for (int x = 0; x < w.size.width; ++x) dst[x] = (src[x] - m) * win[x];
    }
    cv::dft(padded_, out, cv::DFT_COMPLEX_OUTPUT);
}

void PhaseCorrelationEstimator::analyse(const cv::Mat& grey, FrameSpectra& out) {
    // The one conversion of this frame; the tiles and, when it is needed,
    // the global window read from it.
    grey.convertTo(float_, CV_32F);
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey, mean, stddev);
    out.mean = mean[0];
    out.stddev = stddev[0];
    out.has_global = false;
    // With tiles, the whole-frame correlation is only the fallback (and
    // costs as much as all the tiles): it is computed when needed.
    if (tiles_.empty()) global_spectrum(float_, out);
    analyse_tiles(grey, float_, out.tiles, out.tile_stddev);
}

void PhaseCorrelationEstimator::global_spectrum(const cv::Mat& grey_float, FrameSpectra& out) {
    spectrum(grey_float, out.mean, global_window_, out.global);
    out.has_global = true;
}

void PhaseCorrelationEstimator::analyse_tiles(const cv::Mat& grey, const cv::Mat& grey_float,
                                              std::vector<cv::Mat>& spectra,
                                              std::vector<double>& stddevs) {
    spectra.resize(tiles_.size());
    stddevs.resize(tiles_.size());
    // Each tile on its own (in parallel with threads > 1): the same spectra.
    parallel_for(cv::Range(0, int(tiles_.size())), [&](const cv::Range& range) {
        cv::Scalar mean, stddev;
        for (int i = range.start; i < range.end; ++i) {
            cv::meanStdDev(grey(tiles_[i]), mean, stddev);
            stddevs[i] = stddev[0];
            spectrum(grey_float(tiles_[i]), mean[0], tile_window_, spectra[i]);
        }
    });
}

PhaseCorrelationEstimator::Peak PhaseCorrelationEstimator::correlate(const cv::Mat& prev_spectrum,
                                                                     const cv::Mat& curr_spectrum,
                                                                     const Window& w) {
    // Normalised cross-power spectrum curr * conj(prev) / |.|, weighted by
    // the low-pass: its inverse peaks at the shift of curr relative to prev.
    // Scratch per thread: the tiles are correlated in parallel.
    thread_local cv::Mat cross_, surface_;
    cross_.create(w.dft_size, CV_32FC2);
    for (int y = 0; y < w.dft_size.height; ++y) {
        const cv::Vec2f* a = prev_spectrum.ptr<cv::Vec2f>(y);
        const cv::Vec2f* b = curr_spectrum.ptr<cv::Vec2f>(y);
        const float* lp = w.lowpass.ptr<float>(y);
        cv::Vec2f* c = cross_.ptr<cv::Vec2f>(y);
        for (int x = 0; x < w.dft_size.width; ++x) {
            const float re = b[x][0] * a[x][0] + b[x][1] * a[x][1];
            const float im = b[x][1] * a[x][0] - b[x][0] * a[x][1];
            const float mag = std::sqrt(re * re + im * im);
            // A frequency with no energy in either frame carries no phase.
            const float k = mag > 0 ? lp[x] / mag : 0.0f;
            c[x] = {re * k, im * k};
        }
    }
    cv::idft(cross_, surface_, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);

    const CorrelationPeak found = circular_peak(surface_);
    Peak p;
    p.shift_px = found.shift_px;
    p.response = std::clamp(found.value / w.ideal_peak, 0.0, 1.0);
    return p;
}

// Motion blur: a camera moving m px between frames smears each frame over
// up to shutter x m px, and the two frames' smears differ (the shake turns
// between them). Above ~1 / (blur length) cycles/px their phases say where
// each smear went, not where the scene went; the whitened spectrum weighs
// those frequencies as much as any, so on 10 fps extreme shake (a half-frame
// shutter, 8-18 analysis px between frames) phase's shifts were up to 2 px
// from what the MSE-based methods and the clean-frame registration agree on
// (0.88 px RMS, 34 of 149 frames beyond 1 px, full-resolution px). The
// second pass, whose shifts are measured, low-passes the spectrum at
// blur_lowpass_px_cycles / (|m| - blur_onset_px) when that is under
// peak_sigma: a wider peak, located as precisely by the Gaussian fit, from
// the frequencies the blur leaves alone (0.28 px RMS from kmeans there, 2
// pairs beyond 1 px). Motions under 5 analysis px at the defaults are
// fitted as before: a wider peak merges a moving object's with the
// background's in a small tile (the shaky sequence of the estimator tests,
// 240x180 analysis, two objects: 0.051 -> 0.37 px RMS without the onset).
const PhaseCorrelationEstimator::Window& PhaseCorrelationEstimator::second_pass_window(
    const RigidTransform& motion, double corner_px) {
    const double motion_px =
        std::hypot(motion.dx_px, motion.dy_px) + std::abs(motion.angle_rad) * corner_px;
    double sigma = options_.peak_sigma;
    const double k = options_.blur_lowpass_px_cycles, onset = options_.blur_onset_px;
    if (k > 0 && motion_px > onset) sigma = std::min(sigma, k / (motion_px - onset));
    if (!(sigma < options_.peak_sigma)) return tile_window_;
    // Quantised to 0.005 cycles/px, the window is rebuilt only when the
    // motion changes that much, and the result does not hang on the
    // motion's last digit.
    sigma = std::max(options_.min_blur_sigma, 0.005 * std::round(sigma / 0.005));
    if (blur_window_.size != tile_window_.size || blur_sigma_ != sigma) {
        make_window(tile_window_.size, sigma, blur_window_);
        blur_sigma_ = sigma;
    }
    return blur_window_;
}

bool PhaseCorrelationEstimator::is_cached(const cv::Mat& grey) const {
    // Exact comparison, not a pointer or a checksum: the Stabilizer reuses
    // its buffers, and a caller may pass unrelated frames. Comparing 8-bit
    // rows costs a fraction of the conversion and transform it saves.
    if (!prev_valid_ || cached_grey_.size() != grey.size()) return false;
    const std::size_t bytes = std::size_t(grey.cols);
    for (int y = 0; y < grey.rows; ++y)
        if (std::memcmp(grey.ptr(y), cached_grey_.ptr(y), bytes) != 0) return false;
    return true;
}

MotionEstimate PhaseCorrelationEstimator::estimate(const cv::Mat& prev_grey,
                                                   const cv::Mat& curr_grey) {
    CV_Assert(prev_grey.type() == CV_8UC1 && curr_grey.type() == CV_8UC1);
    CV_Assert(prev_grey.size() == curr_grey.size());
    // Too small to hold a shift and a window worth the name.
    if (prev_grey.cols < 16 || prev_grey.rows < 16) return {};
    if (prev_grey.size() != layout_size_) layout(prev_grey.size());

    if (!is_cached(prev_grey)) analyse(prev_grey, prev_);
    analyse(curr_grey, curr_);
    const MotionEstimate result = measure(prev_grey, curr_grey);
    // The current frame is the next call's previous one.
    curr_grey.copyTo(cached_grey_);
    std::swap(prev_, curr_);
    prev_valid_ = true;
    return result;
}

PhaseCorrelationEstimator::TileFit PhaseCorrelationEstimator::fit_tiles(
    const std::vector<cv::Mat>& curr_tiles, const std::vector<double>& curr_stddev,
    const cv::Point2d& centre, const Window& window) {
    TileFit fit;
    const double min_std = options_.min_stddev_grey;
    correspondences_.clear();
    responses_.clear();
    // The tiles' peaks in parallel (threads), then taken in tile order.
    peaks_.assign(tiles_.size(), Peak{});
    parallel_for(cv::Range(0, int(tiles_.size())), [&](const cv::Range& range) {
        for (int i = range.start; i < range.end; ++i)
            if (prev_.tile_stddev[i] >= min_std && curr_stddev[i] >= min_std)
                peaks_[i] = correlate(prev_.tiles[i], curr_tiles[i], window);
    });
    for (std::size_t i = 0; i < tiles_.size(); ++i) {
        if (!(prev_.tile_stddev[i] >= min_std) || !(curr_stddev[i] >= min_std)) continue;
        ++fit.textured;
        const Peak& p = peaks_[i];
        if (p.response < options_.min_tile_response) continue;
        const cv::Rect& t = tiles_[i];
        correspondences_.points.emplace_back(t.x + (t.width - 1) * 0.5, t.y + (t.height - 1) * 0.5);
        correspondences_.flows.push_back(p.shift_px);
        responses_.push_back(p.response);
    }
    const int n = int(correspondences_.size());
    const int min_tiles = std::max(3, options_.min_tiles);
    if (n < min_tiles) return fit;

    // Robust fit from the median tile shift: the tiles on a moving object
    // are a minority, but the object may hold the global peak, since the
    // Hanning window favours the frame's centre. Its scale is annealed as in
    // method=block (from 1 px: the median is off by the rotation at the
    // outer tiles) so that an object moving within ~2 px of the background
    // is not averaged in; then a fit on the agreeing tiles weighted by their
    // peak strength: a sharper peak is a more precise shift.
    std::vector<double> fx(n), fy(n);
    for (int i = 0; i < n; ++i) {
        fx[i] = correspondences_.flows[i].x;
        fy[i] = correspondences_.flows[i].y;
    }
    RigidTransform robust{median_of(fx), median_of(fy), 0.0};
    for (double cap_px : {1.0, 0.5, 0.25})
        robust = fit_rigid_robust(correspondences_, centre, robust, {}, 5, 0.25, cap_px);
    auto agreeing = [&](const RigidTransform& t) {
        std::vector<int> members;
        for (int i = 0; i < n; ++i)
            if (rigid_residual(correspondences_, i, t, centre) < options_.inlier_threshold_px)
                members.push_back(i);
        return members;
    };
    // Only tiles close to the robust fit enter the weighted one: a tile
    // straddling a moving object's edge peaks between the two motions, within
    // a pixel of the background's (the floor loosens with noisier shifts).
    std::vector<double> residuals(n);
    for (int i = 0; i < n; ++i) residuals[i] = rigid_residual(correspondences_, i, robust, centre);
    const double threshold =
        std::max(options_.fit_threshold_px, 3.0 * 1.4826 * median_of(residuals));
    std::vector<int> inliers;
    for (int i = 0; i < n; ++i)
        if (residuals[i] < threshold) inliers.push_back(i);
    if (int(inliers.size()) < min_tiles) return fit;
    fit.motion = fit_rigid_least_squares(correspondences_, centre, responses_, inliers);
    const std::vector<int> support = agreeing(fit.motion);
    std::vector<double> agreeing_responses;
    for (int i : support) agreeing_responses.push_back(responses_[i]);
    fit.ok = int(support.size()) >= min_tiles;
    fit.support = int(support.size());
    fit.strength = median_of(agreeing_responses);
    return fit;
}

MotionEstimate PhaseCorrelationEstimator::measure(const cv::Mat& prev_grey,
                                                  const cv::Mat& curr_grey) {
    MotionEstimate result;
    const cv::Size size = curr_grey.size();
    const cv::Point2d centre = frame_centre(size);
    // A flat frame has no phase to correlate: what comes out is noise, or
    // with the mean removed nothing at all.
    const double min_std = options_.min_stddev_grey;
    if (!(prev_.stddev >= min_std) || !(curr_.stddev >= min_std)) return result;
    const double full = std::max(1e-6, options_.full_confidence_response);

    // The whole-frame peak, computed once and only when needed. Its spectra
    // exist already without tiles; with tiles they are made now, for the
    // frames that lack them (the previous one may have been analysed for a
    // fit that succeeded).
    bool have_global = false;
    Peak global;
    const auto global_peak = [&]() -> const Peak& {
        if (have_global) return global;
        for (auto [grey, spectra] :
             {std::pair{&prev_grey, &prev_}, std::pair{&curr_grey, &curr_}}) {
            if (spectra->has_global) continue;
            grey->convertTo(float_, CV_32F);
            global_spectrum(float_, *spectra);
        }
        global = correlate(prev_.global, curr_.global, global_window_);
        have_global = true;
        return global;
    };

    int textured = 0;      // tiles of the first pass not flat in either frame
    int global_agree = 0;  // of those, agreeing with the global translation
    if (!tiles_.empty()) {
        TileFit fit = fit_tiles(curr_.tiles, curr_.tile_stddev, centre, tile_window_);
        textured = fit.textured;
        const double corner_px = std::hypot(centre.x, centre.y);
        if (!fit.ok) {
            const Peak& g = global_peak();
            const RigidTransform translation{g.shift_px.x, g.shift_px.y, 0.0};
            // The tiles say how far to trust the global translation: those
            // agreeing with it (counted now, on the first pass's tiles).
            for (int i = 0; i < int(correspondences_.size()); ++i)
                if (rigid_residual(correspondences_, i, translation, centre) <
                    options_.inlier_threshold_px)
                    ++global_agree;
            if (g.response >= options_.min_response)
                fit = recentred_on_global(curr_grey, translation, centre);
        }
        // Rotation smears the tile peaks (the fitted translation is off by
        // up to 0.07 px at 1.5 deg), and a large shift leaves the tiles
        // little overlap (0.1-0.2 px off at 20 px). Undo the fitted motion
        // on the current frame and fit the tiles again: what is left is
        // nearly no motion, where the peak fit is at its most precise. (The
        // global peak would not do for this: it merges a moving object's
        // peak into the background's when their motions are ~2 px apart.)
        // The translation undone is rounded to whole pixels: a sub-pixel
        // bilinear shift is an asymmetric filter whose phase biases the
        // second fit (0.1 px at full resolution at a shift of x.75, measured);
        // under a rotation the interpolation phase varies over the frame and
        // averages out.
        const RigidTransform m{double(std::lround(fit.motion.dx_px)),
                               double(std::lround(fit.motion.dy_px)), fit.motion.angle_rad};
        if (fit.ok && std::abs(m.angle_rad) * corner_px + std::hypot(m.dx_px, m.dy_px) >
                          options_.recentre_min_px) {
            const TileFit second = fit_with_motion_undone(
                curr_grey, m, centre, second_pass_window(fit.motion, corner_px));
            if (second.ok) fit = second;
        }
        if (fit.ok) {
            result.motion = fit.motion;
            result.ok = true;
            result.support = fit.support;
            result.confidence = std::min(1.0, fit.strength / full) * double(fit.support) /
                                std::max(1, fit.textured);
            return result;
        }
    }

    // Translation only, from the whole-frame peak.
    const Peak& g = global_peak();
    if (!(g.response >= options_.min_response)) return result;
    result.motion = {g.shift_px.x, g.shift_px.y, 0.0};
    result.ok = true;
    result.confidence = std::min(1.0, g.response / full);
    result.support = 1;
    // The tiles (if any) say how far to trust it: those agreeing with it.
    if (textured > 0) {
        result.support = global_agree;
        result.confidence *= double(global_agree) / textured;
    }
    return result;
}

// Where the tiles lost each other, a shift beyond a good part of a tile
// leaves them too little overlap for a peak above min_tile_response (on
// extreme shake at 10 fps, 21 analysis px down a 60 px tile: bench/compare
// extreme-shake, seed 3, frame 37); the whole frame still has its peak.
// Its translation, undone on the current frame as the first pass's motion
// is, gives the tiles back their overlap, and their fit the rotation and a
// confidence (the second pass then refines it as any first pass). Without
// it the translation alone had no agreeing tile, confidence 0, and the
// frame was held: a 45 px motion left out of the path, 2.09x on seed 3
// against the other methods' 3.9x. Only for shifts the tiles cannot hold:
// where they failed at a small one, the frame is flat or torn, and a fit
// after the global peak (which may be an object's) is not to be believed
// more than before.
PhaseCorrelationEstimator::TileFit PhaseCorrelationEstimator::recentred_on_global(
    const cv::Mat& curr_grey, const RigidTransform& translation, const cv::Point2d& centre) {
    // A fifth of a 60 px tile, 12 px: within that the tiles' peaks still
    // stand out (the first pass fits the 15 px steps of extreme shake).
    constexpr double kRecentreTileFraction = 0.2;
    const double tile_side = std::min(tile_window_.size.width, tile_window_.size.height);
    if (!(std::hypot(translation.dx_px, translation.dy_px) > kRecentreTileFraction * tile_side))
        return {};
    const RigidTransform m{double(std::lround(translation.dx_px)),
                           double(std::lround(translation.dy_px)), 0.0};
    return fit_with_motion_undone(curr_grey, m, centre,
                                  second_pass_window(translation, std::hypot(centre.x, centre.y)));
}

PhaseCorrelationEstimator::TileFit PhaseCorrelationEstimator::fit_with_motion_undone(
    const cv::Mat& curr_grey, const RigidTransform& m, const cv::Point2d& centre,
    const Window& window) {
    // compensated(q) = curr(m(q)) ~ prev(q): prev -> compensated is what m missed.
    cv::warpAffine(curr_grey, compensated_, cv::Mat(to_matrix(m, centre)), curr_grey.size(),
                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    compensated_.convertTo(float_, CV_32F);
    analyse_tiles(compensated_, float_, compensated_tiles_, compensated_stddev_);
    TileFit fit = fit_tiles(compensated_tiles_, compensated_stddev_, centre, window);
    if (fit.ok) fit.motion = compose(m, fit.motion);
    return fit;
}

}  // namespace disstab
