#include "estimators/harris_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "estimators/corner_detection.hpp"
#include "estimators/patch_match.hpp"

namespace disstab {

namespace {

struct DistinctMatch {
    cv::Point2d position;  ///< matched template centre, sub-pixel
    double ratio = 1.0;    ///< best SSD / best SSD away from it: near 1 is ambiguous
    bool ok = false;
};

// match_patch, and how distinct its minimum is.
DistinctMatch match_distinct(const cv::Mat& image, const cv::Mat& templ, cv::Point centre,
                             int radius_px, cv::Mat& ssd) {
    DistinctMatch m;
    const PatchMatch best = match_patch(image, templ, centre, radius_px, ssd);
    if (!best.ok) return m;

    // Distinctiveness: the best cost two or more pixels away from the
    // minimum. Its immediate neighbours are excluded since a smooth patch is
    // always similar to itself shifted by one pixel.
    const cv::Point at = best.at;
    double second = std::numeric_limits<double>::infinity();
    for (int y = 0; y < ssd.rows; ++y) {
        const float* row = ssd.ptr<float>(y);
        const bool near_row = std::abs(y - at.y) <= 1;
        for (int x = 0; x < ssd.cols; ++x)
            if (!(near_row && std::abs(x - at.x) <= 1)) second = std::min(second, double(row[x]));
    }
    m.position = best.position;
    m.ratio = second > 0 ? std::max(0.0, best.best_ssd) / second : 1.0;
    m.ok = std::isfinite(second);
    return m;
}

// A similarity about `centre`: q = scale R(angle) (p - centre) + centre + t.
struct Similarity {
    RigidTransform rigid;  ///< rotation and translation
    double scale = 1.0;
};

cv::Point2d apply(const Similarity& s, const cv::Point2d& p, const cv::Point2d& centre) {
    const double c = std::cos(s.rigid.angle_rad) * s.scale;
    const double sn = std::sin(s.rigid.angle_rad) * s.scale;
    const cv::Point2d d = p - centre;
    return {c * d.x - sn * d.y + centre.x + s.rigid.dx_px,
            sn * d.x + c * d.y + centre.y + s.rigid.dy_px};
}

double residual(const Correspondences& c, int i, const Similarity& s, const cv::Point2d& centre) {
    const cv::Point2d d = c.points[i] + c.flows[i] - apply(s, c.points[i], centre);
    return std::hypot(d.x, d.y);
}

// Weighted least-squares similarity (Umeyama, "Least-squares estimation of
// transformation parameters between two point patterns", PAMI 13(4), 1991,
// in 2-D): rigid_fit's Procrustes with the scale left free. Fitting the
// scale keeps a zoom from being absorbed into the rotation and translation.
Similarity fit_similarity(const Correspondences& c, const cv::Point2d& centre,
                          const std::vector<double>& weights) {
    double sw = 0;
    cv::Point2d mp(0, 0), mq(0, 0);
    for (std::size_t i = 0; i < c.size(); ++i) {
        sw += weights[i];
        mp += weights[i] * c.points[i];
        mq += weights[i] * (c.points[i] + c.flows[i]);
    }
    if (!(sw > 0)) return {};
    mp *= 1.0 / sw;
    mq *= 1.0 / sw;
    double sdot = 0, scross = 0, saa = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
        const cv::Point2d a = c.points[i] - mp;
        const cv::Point2d b = c.points[i] + c.flows[i] - mq;
        sdot += weights[i] * (a.x * b.x + a.y * b.y);
        scross += weights[i] * (a.x * b.y - a.y * b.x);
        saa += weights[i] * (a.x * a.x + a.y * a.y);
    }
    Similarity s;
    s.rigid.angle_rad = (sdot == 0 && scross == 0) ? 0.0 : std::atan2(scross, sdot);
    // All points at one place: no rotation or scale is observable.
    s.scale = saa > 0 ? std::hypot(sdot, scross) / saa : 1.0;
    if (!(s.scale > 0)) s.scale = 1.0;
    const cv::Point2d mapped = apply(s, mp, centre);
    s.rigid.dx_px = mq.x - mapped.x;
    s.rigid.dy_px = mq.y - mapped.y;
    return s;
}

// Tukey-reweighted similarity, the scheme of fit_rigid_robust: residual
// scale from the MAD, cut-off 4.685 sigma, but the cut-off is floored at
// min_cutoff_px rather than sigma at 0.25 px. Tracks are good to ~0.1 px
// here, and an object moving a pixel or so against the background must fall
// outside the cut-off, or the fit settles between the two (with the
// similarity's zoom soaking up the difference on the object's side).
Similarity fit_similarity_robust(const Correspondences& c, const cv::Point2d& centre,
                                 const Similarity& initial, int iterations, double min_cutoff_px) {
    Similarity s = initial;
    std::vector<double> weights(c.size()), residuals(c.size());
    for (int it = 0; it < iterations; ++it) {
        for (std::size_t i = 0; i < c.size(); ++i) residuals[i] = residual(c, int(i), s, centre);
        const double cutoff = std::max(min_cutoff_px, 4.685 * 1.4826 * median_of(residuals));
        double total = 0;
        for (std::size_t i = 0; i < c.size(); ++i) {
            const double u = residuals[i] / cutoff;
            weights[i] = u < 1.0 ? (1 - u * u) * (1 - u * u) : 0.0;
            total += weights[i];
        }
        if (!(total > 0)) break;
        s = fit_similarity(c, centre, weights);
    }
    return s;
}

// MSAC's truncated quadratic (Torr and Zisserman 2000): how well a motion
// explains the tracks, each counting at most cap_px^2. Lower is better.
double msac_cost(const Correspondences& c, const Similarity& s, const cv::Point2d& centre,
                 double cap_px) {
    double cost = 0;
    for (int i = 0; i < int(c.size()); ++i)
        cost += std::min(std::pow(residual(c, i, s, centre), 2), cap_px * cap_px);
    return cost;
}

int count_support(const Correspondences& c, const Similarity& s, const cv::Point2d& centre,
                  double threshold_px) {
    int support = 0;
    for (int i = 0; i < int(c.size()); ++i)
        if (residual(c, i, s, centre) < threshold_px) ++support;
    return support;
}

// The robust fit converges to the population it starts nearest to, so it is
// run from three starts and the one with the lowest MSAC cost wins: the
// prior (the coarse level's motion), the median vector (what kmeans starts
// from), and the best of `hypotheses` similarities through two tracks
// (RANSAC, Fischler and Bolles 1981; a fixed seed keeps it deterministic).
Similarity fit_best_start(const Correspondences& c, const cv::Point2d& centre,
                          const Similarity& prior, int iterations, double tolerance_px,
                          int hypotheses) {
    const int n = int(c.size());
    std::vector<double> fx(n), fy(n);
    for (int i = 0; i < n; ++i) {
        fx[i] = c.flows[i].x;
        fy[i] = c.flows[i].y;
    }
    Similarity median;
    median.rigid = {median_of(fx), median_of(fy), 0.0};

    Similarity hypothesis;
    double hypothesis_cost = std::numeric_limits<double>::infinity();
    cv::RNG rng(0x5eed);
    Correspondences pair;
    const std::vector<double> unit(2, 1.0);
    for (int h = 0; h < hypotheses && n >= 2; ++h) {
        const int i = rng.uniform(0, n), j = rng.uniform(0, n);
        // Two close points pin the rotation and the zoom poorly.
        const cv::Point2d baseline = c.points[i] - c.points[j];
        if (i == j || std::hypot(baseline.x, baseline.y) < 20.0) continue;
        pair.points = {c.points[i], c.points[j]};
        pair.flows = {c.flows[i], c.flows[j]};
        const Similarity s = fit_similarity(pair, centre, unit);
        if (std::abs(s.scale - 1.0) > 0.2) continue;  // not between consecutive frames
        const double cost = msac_cost(c, s, centre, tolerance_px);
        if (cost < hypothesis_cost) {
            hypothesis_cost = cost;
            hypothesis = s;
        }
    }

    Similarity best;
    double best_cost = std::numeric_limits<double>::infinity();
    for (const Similarity& start : {prior, median, hypothesis}) {
        const Similarity s = fit_similarity_robust(c, centre, start, iterations, tolerance_px);
        const double cost = msac_cost(c, s, centre, tolerance_px);
        if (cost < best_cost) {
            best_cost = cost;
            best = s;
        }
    }
    return best;
}

}  // namespace

HarrisEstimator::HarrisEstimator(const HarrisOptions& options) : options_(options) {
    options_.patch_px = std::max(3, options_.patch_px | 1);
    options_.search_radius_px = std::max(2, options_.search_radius_px);
    options_.coarse_radius_px = std::max(2, options_.coarse_radius_px);
    options_.backward_radius_px = std::max(2, options_.backward_radius_px);
}

// R = det(M) - k trace(M)^2 of the structure tensor M = G_sigma * [gx^2,
// gx gy; gx gy, gy^2] (Harris and Stephens). cv::cornerHarris would do this
// with a box window; the Gaussian window of the paper makes the response
// isotropic, so the tensor is built here.
void HarrisEstimator::detect_corners(const cv::Mat& grey, int max_corners, int min_distance_px,
                                     std::vector<cv::Point>& out) {
    // Sobel 3x3 sums a central difference over 2 px with weights 1, 2, 1:
    // 1/8 turns it into grey levels per pixel, the units of min_response.
    cv::Sobel(grey, gx_, CV_32F, 1, 0, 3, 1.0 / 8.0);
    cv::Sobel(grey, gy_, CV_32F, 0, 1, 3, 1.0 / 8.0);
    structure_tensor(gx_, gy_, {TensorWindow::Kind::Gaussian, options_.tensor_sigma_px}, tensor_);
    response_.create(grey.size(), CV_32F);
    const float k = float(options_.k);
    for (int y = 0; y < grey.rows; ++y) {
        const float *a = tensor_.jxx.ptr<float>(y), *b = tensor_.jyy.ptr<float>(y),
                    *c = tensor_.jxy.ptr<float>(y);
        float* r = response_.ptr<float>(y);
        for (int x = 0; x < grey.cols; ++x)
            r[x] = a[x] * b[x] - c[x] * c[x] - k * (a[x] + b[x]) * (a[x] + b[x]);
    }

    // A corner is the largest response of its 3x3 neighbourhood, away from
    // the border where its patch would leave the frame (it could not be
    // matched); min_distance_px then thins them, strongest first.
    const float floor = float(options_.min_response);
    local_maxima(response_, options_.patch_px / 2 + 1, floor, dilated_, candidates_);
    // quality_level is relative to the reference_rank-th strongest corner,
    // not the strongest: R grows with contrast^4, so a few tiny bright spots
    // (an LED, an OSD dot) would otherwise set a threshold that silences
    // every texture corner of the frame.
    if (!candidates_.empty()) {
        const std::size_t rank =
            std::min(candidates_.size() - 1, std::size_t(std::max(0, options_.reference_rank)));
        const float threshold =
            std::max(floor, float(options_.quality_level * candidates_[rank].response));
        while (!candidates_.empty() && candidates_.back().response < threshold)
            candidates_.pop_back();
    }
    thin_by_distance(candidates_, grey.size(), min_distance_px, max_corners, out);
}

// SSD tracks with two checks: distinct (SSD ratio) and consistent
// (forward-backward).
void HarrisEstimator::track(const cv::Mat& prev, const cv::Mat& curr,
                            const std::vector<cv::Point>& corners,
                            const std::vector<cv::Point2d>& predicted, int radius_px, double scale,
                            Correspondences& out) {
    out.clear();
    const int half = options_.patch_px / 2;
    const int side = options_.patch_px;
    for (std::size_t i = 0; i < corners.size(); ++i) {
        const cv::Point p = corners[i];
        const cv::Point guess = predicted.empty() ? p
                                                  : cv::Point(int(std::lround(predicted[i].x)),
                                                              int(std::lround(predicted[i].y)));
        const cv::Mat templ = prev(cv::Rect(p.x - half, p.y - half, side, side));
        const DistinctMatch fwd = match_distinct(curr, templ, guess, radius_px, ssd_);
        // Repeated texture and edges match several places almost equally.
        if (!fwd.ok || fwd.ratio > options_.max_ssd_ratio) continue;

        // Forward-backward (Kalal, Mikolajczyk and Matas 2010): the patch at
        // the match, searched for in the previous frame, must lead back to
        // the corner. Occlusions and moving boundaries fail this.
        const cv::Point qi(int(std::lround(fwd.position.x)), int(std::lround(fwd.position.y)));
        if (qi.x < half || qi.y < half || qi.x + half >= curr.cols || qi.y + half >= curr.rows)
            continue;
        const cv::Mat back_templ = curr(cv::Rect(qi.x - half, qi.y - half, side, side));
        const DistinctMatch back =
            match_distinct(prev, back_templ, p, options_.backward_radius_px, ssd_);
        if (!back.ok) continue;
        // From the rounded qi the way back ends at p moved by the rounding.
        const cv::Point2d fb = back.position - (cv::Point2d(p) + cv::Point2d(qi) - fwd.position);
        if (std::hypot(fb.x, fb.y) > options_.max_fb_error_px) continue;

        out.points.push_back(cv::Point2d(p) * scale);
        out.flows.push_back((fwd.position - cv::Point2d(p)) * scale);
    }
}

MotionEstimate HarrisEstimator::estimate(const cv::Mat& prev_grey, const cv::Mat& curr_grey) {
    MotionEstimate result;
    CV_Assert(prev_grey.type() == CV_8UC1 && curr_grey.type() == CV_8UC1);
    CV_Assert(prev_grey.size() == curr_grey.size());
    const int needed = options_.patch_px + 2 * options_.search_radius_px + 2;
    if (prev_grey.cols < needed || prev_grey.rows < needed) return result;

    detect_corners(prev_grey, options_.max_corners, options_.min_distance_px, corners_);
    const int detected = int(corners_.size());
    if (detected < options_.min_support) return result;
    const cv::Point2d centre = frame_centre(prev_grey.size());

    // Ours: coarse to fine. The deck searches each corner's neighbourhood
    // for the whole motion; here the corners of a coarse pyramid level are
    // tracked first over coarse_radius_px (2^level times that in analysis
    // pixels: large shifts, cheaply), and the similarity they agree on
    // predicts where each corner is in the current frame, rotation
    // included, so that the full-resolution search only covers
    // search_radius_px around it. Two things were tried first and failed
    // the moving-object tests: a global phase-correlation guess (a rotating
    // background smears its peak while an object moving in one piece keeps
    // a sharp one, and the guess followed the object), and a quarter-size
    // coarse level at 320x240 (11 px patches there straddle the object's
    // boundary, and the prior went half-way to the object).
    Similarity prior;
    int level = 0;
    if (options_.coarse_width_px > 0) {
        level = 1;
        while ((prev_grey.cols >> (level + 1)) >= options_.coarse_width_px) ++level;
        // A level where patches cover much of the frame is no use (objects
        // and the background mix in every patch).
        while (level > 0 &&
               (std::min(prev_grey.cols, prev_grey.rows) >> level) < 4 * options_.patch_px)
            --level;
    }
    if (level > 0) {
        prev_grey.copyTo(coarse_prev_);
        curr_grey.copyTo(coarse_curr_);
        for (int l = 0; l < level; ++l) {
            cv::pyrDown(coarse_prev_, scratch_);
            std::swap(coarse_prev_, scratch_);
            cv::pyrDown(coarse_curr_, scratch_);
            std::swap(coarse_curr_, scratch_);
        }
        const int f = 1 << level;
        // pyrDown keeps every other pixel: coarse pixel x is analysis pixel f x.
        detect_corners(coarse_prev_, options_.max_corners / 2,
                       std::max(2, options_.min_distance_px / f), coarse_corners_);
        auto coarse_prior = [&](int radius_px) {
            track(coarse_prev_, coarse_curr_, coarse_corners_, {}, radius_px, f, coarse_tracks_);
            if (int(coarse_tracks_.size()) < options_.min_support) return false;
            const Similarity s = fit_best_start(coarse_tracks_, centre, {}, options_.fit_iterations,
                                                options_.fit_tolerance_px * f, options_.hypotheses);
            if (count_support(coarse_tracks_, s, centre, options_.inlier_threshold_px * f) <
                options_.min_support)
                return false;
            prior = s;
            return true;
        };
        // A motion beyond the coarse search (extreme shake at 10 fps: 22
        // analysis px in one frame, where 2 x 8 + 4 reach 20) leaves no
        // track there and none at full resolution: no estimate, and the
        // frame was held, its 45 px left out of the path (1.90x on seed 3
        // against the other methods' 3.9x). Searched again twice as far,
        // only then: a wider search meets more look-alikes (the SSD ratio
        // test drops them), and costs four times as much.
        if (!coarse_prior(options_.coarse_radius_px)) coarse_prior(2 * options_.coarse_radius_px);
    }
    predicted_.resize(corners_.size());
    for (std::size_t i = 0; i < corners_.size(); ++i)
        predicted_[i] = apply(prior, corners_[i], centre);
    track(prev_grey, curr_grey, corners_, predicted_, options_.search_radius_px, 1.0, tracks_);
    const int n = int(tracks_.size());
    if (n < options_.min_support) return result;

    const Similarity fit = fit_best_start(tracks_, centre, prior, options_.fit_iterations,
                                          options_.fit_tolerance_px, options_.hypotheses);
    const int support = count_support(tracks_, fit, centre, options_.inlier_threshold_px);

    // fit.scale is the zoom between the frames. Under motion-model=rigid it
    // is dropped from the report, but fitting it still matters: under a zoom
    // a rigid fit sees residuals growing towards the edges and its
    // reweighting discards the outer tracks, which are the ones that pin the
    // rotation. Under similarity it is reported, in ZoomedTransform's form
    // (q = c + s (R (p - c) + t / s)).
    result.motion = fit.rigid;
    if (options_.report_scale && fit.scale > 0) {
        result.scale = fit.scale;
        result.motion.dx_px /= fit.scale;
        result.motion.dy_px /= fit.scale;
    }
    result.ok = support >= options_.min_support && std::isfinite(fit.rigid.dx_px) &&
                std::isfinite(fit.rigid.dy_px) && std::isfinite(fit.rigid.angle_rad);
    result.support = support;
    // Share of the detected corners whose track agrees with the motion,
    // discounted when there were few corners at all.
    const double coverage = std::min(1.0, detected / (4.0 * options_.min_support));
    result.confidence = result.ok ? double(support) / detected * coverage : 0.0;
    if (!result.ok) {
        result.motion = {};
        result.scale = 1.0;
    }
    return result;
}

}  // namespace disstab
