#include "estimators/anisotropy_estimator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "estimators/corner_detection.hpp"
#include "estimators/patch_match.hpp"

namespace disstab {

namespace {

// Robust spread of a sample: 1.4826 MAD estimates the standard deviation of
// the inliers, where one bad match at a short lever arm would dominate the
// plain variance.
double robust_spread(const std::vector<double>& values, double median) {
    std::vector<double> dev(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) dev[i] = std::abs(values[i] - median);
    return 1.4826 * median_of(dev);
}

}  // namespace

AnisotropyEstimator::AnisotropyEstimator(const AnisotropyOptions& options) : options_(options) {
    options_.window_px = std::max(3, options_.window_px | 1);
    options_.search_px = std::max(5, options_.search_px | 1);
}

// The deck normalises each frame's intensities so that brightness changes
// do not matter; of the ways to do it, zero mean and unit standard deviation
// (ours) makes the match, and the quality threshold, indifferent to both
// exposure and contrast, and unlike min-max it does not hang on two pixels.
// A flat frame has nothing to normalise: stretching its noise would only
// invent corners.
bool AnisotropyEstimator::normalise(const cv::Mat& grey, cv::Mat& out) const {
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey, mean, stddev);
    if (!(stddev[0] >= options_.min_stddev_grey)) return false;
    grey.convertTo(out, CV_32F, 1.0 / stddev[0], -mean[0] / stddev[0]);
    return true;
}

// Prewitt gradients, their structure tensor averaged over window_px^2:
//   energy E = l1 + l2 (mean squared gradient),
//   coherence c = ((l1 - l2) / (l1 + l2))^2, 0 when no direction dominates,
//   1 on a straight edge. (The deck's dominant-direction share l1/E is
//   (1 + sqrt(c)) / 2: the same test.)
// Cornerness E (1 - c) = 4 l1 l2 / (l1 + l2) is large only where both hold:
// strong gradient and no dominant direction.
void AnisotropyEstimator::detect_corners(const cv::Mat& norm) {
    // Prewitt: a central difference over 2 px averaged over 3 rows; 1/6 makes
    // it a gradient per pixel.
    static const cv::Mat kx = (cv::Mat_<float>(3, 3) << -1, 0, 1, -1, 0, 1, -1, 0, 1) / 6.0;
    static const cv::Mat ky = kx.t();
    cv::filter2D(norm, gx_, CV_32F, kx, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    cv::filter2D(norm, gy_, CV_32F, ky, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    structure_tensor(gx_, gy_, {TensorWindow::Kind::Box, double(options_.window_px)}, tensor_);

    cornerness_.create(norm.size(), CV_32F);
    const float max_coherence = float(options_.max_coherence);
    for (int y = 0; y < norm.rows; ++y) {
        const float *a = tensor_.jxx.ptr<float>(y), *b = tensor_.jyy.ptr<float>(y),
                    *c = tensor_.jxy.ptr<float>(y);
        float* out = cornerness_.ptr<float>(y);
        for (int x = 0; x < norm.cols; ++x) {
            const float energy = a[x] + b[x];
            // (l1 - l2)^2, from the tensor's entries.
            const float anisotropy = (a[x] - b[x]) * (a[x] - b[x]) + 4 * c[x] * c[x];
            const float coherence = energy > 0 ? anisotropy / (energy * energy) : 1.0f;
            out[x] = coherence <= max_coherence ? energy * (1 - coherence) : 0.0f;
        }
    }

    // Local maxima (3x3) at least quality_level of the strongest, strongest
    // first, thinned to min_distance_px. Edges and flat areas have a
    // cornerness of exactly 0 and are never corners, whatever the
    // threshold: the floor is the smallest positive float.
    double strongest = 0;
    cv::minMaxLoc(cornerness_, nullptr, &strongest);
    const float threshold = std::max(float(options_.quality_level * strongest),
                                     std::numeric_limits<float>::denorm_min());
    local_maxima(cornerness_, options_.window_px / 2 + 1, threshold, dilated_, candidates_);
    thin_by_distance(candidates_, norm.size(), options_.min_distance_px, options_.max_corners,
                     corners_);
}

// Each corner's window_px patch searched for in a search_px window of the
// current frame around the same place (the deck: 41x41, +-20 px), by SSD of
// the normalised frames. Mutual consent: the patch at the match, searched
// for in the previous frame over the same window, must lead back to the
// corner; a match that another place of the previous frame explains better
// is dropped.
void AnisotropyEstimator::match(const cv::Mat& norm_prev, const cv::Mat& norm_curr,
                                cv::Point offset) {
    vectors_.clear();
    const int half = options_.window_px / 2;
    const int radius = options_.search_px / 2;
    const cv::Size patch(options_.window_px, options_.window_px);
    // Every position of both windows is tried (match_patch_best: the same
    // minimum as the whole cost map), but each sum stops once it exceeds the
    // best so far. The first position tried forward is where the last
    // matched corner went (the camera moves all corners alike), backward the
    // corner itself: the bound is then tight from the start and most sums
    // stop after a row or two. That only makes the search cheaper.
    cv::Point last_flow = offset;
    for (const cv::Point& p : corners_) {
        const cv::Mat templ = norm_prev(cv::Rect(cv::Point(p.x - half, p.y - half), patch));
        const PatchMatch fwd =
            match_patch_best(norm_curr, templ, p + offset, radius, p + last_flow);
        if (!fwd.ok) continue;
        const cv::Point2d q = fwd.position;
        const cv::Point qi(int(std::lround(q.x)), int(std::lround(q.y)));
        if (qi.x < half || qi.y < half || qi.x + half >= norm_curr.cols ||
            qi.y + half >= norm_curr.rows)
            continue;
        const cv::Mat back_templ = norm_curr(cv::Rect(cv::Point(qi.x - half, qi.y - half), patch));
        const PatchMatch back = match_patch_best(norm_prev, back_templ, qi - offset, radius, p);
        if (!back.ok) continue;
        // From the rounded qi the way back ends at p moved by the rounding.
        const cv::Point2d miss = back.position - (cv::Point2d(p) + cv::Point2d(qi) - q);
        if (std::hypot(miss.x, miss.y) > options_.mutual_tolerance_px) continue;
        vectors_.points.emplace_back(p);
        vectors_.flows.push_back(q - cv::Point2d(p));
        last_flow = qi - p;
    }
}

cv::Point2d AnisotropyEstimator::median_flow() const {
    const std::size_t n = vectors_.size();
    std::vector<double> u(n), v(n);
    for (std::size_t i = 0; i < n; ++i) {
        u[i] = vectors_.flows[i].x;
        v[i] = vectors_.flows[i].y;
    }
    return {median_of(u), median_of(v)};
}

RigidTransform AnisotropyEstimator::median_and_pivot(cv::Size size) {
    const int n = int(vectors_.size());
    // Translation: the median U and the median V of the vectors.
    const cv::Point2d t = median_flow();

    // Rotation: what is left of each vector after the translation turns its
    // point about the rotation centre. The median vector is the motion near
    // the median point of the corners, so the centre of what is left is
    // wherever those corners are: five candidate pivots, the one about which
    // the angles agree best wins.
    const cv::Point2d centre = frame_centre(size);
    const double w = size.width - 1, h = size.height - 1;
    const std::array<cv::Point2d, 5> pivots = {
        centre, cv::Point2d(w / 3, h / 3), cv::Point2d(2 * w / 3, h / 3),
        cv::Point2d(w / 3, 2 * h / 3), cv::Point2d(2 * w / 3, 2 * h / 3)};
    // Below this length a residual vector has no direction to test (its
    // angle about any pivot is ~0, which is what it says).
    const double min_vector_px = 0.25;
    const int min_angles = std::max(3, options_.min_support / 2);
    double best_spread = std::numeric_limits<double>::infinity(), angle = 0.0;
    int best = -1;
    std::vector<double> angles;
    for (int k = 0; k < int(pivots.size()); ++k) {
        angles.clear();
        for (int i = 0; i < n; ++i) {
            const cv::Point2d arm = vectors_.points[i] - pivots[k];
            const cv::Point2d r = vectors_.flows[i] - t;
            const double arm_px = std::hypot(arm.x, arm.y), r_px = std::hypot(r.x, r.y);
            // Near the pivot the angle is the matching error over a short
            // lever: no information.
            if (arm_px < options_.min_arm_px) continue;
            // A radial vector moves the point towards or away from the pivot:
            // it carries no rotation (a mismatch, a zoom, a moving object).
            const bool radial = std::abs(arm.dot(r)) > options_.max_radial_cos * arm_px * r_px;
            if (r_px >= min_vector_px && radial) continue;
            const cv::Point2d moved = arm + r;
            angles.push_back(std::atan2(arm.x * moved.y - arm.y * moved.x, arm.dot(moved)));
        }
        if (int(angles.size()) < min_angles) continue;
        const double median = median_of(angles);
        const double spread = robust_spread(angles, median);
        if (spread < best_spread) {
            best_spread = spread;
            best = k;
            angle = median;
        }
    }
    last_pivot_ = best;
    // p' = R (p - o) + o + t about the pivot o is, about the frame centre,
    // R (p - c) + c + t + (R - I)(c - o).
    const cv::Point2d o = best >= 0 ? pivots[best] : centre;
    const double ca = std::cos(angle), sa = std::sin(angle);
    const cv::Point2d d = centre - o;
    return {t.x + (ca - 1) * d.x - sa * d.y, t.y + sa * d.x + (ca - 1) * d.y, angle};
}

MotionEstimate AnisotropyEstimator::estimate(const cv::Mat& prev_grey, const cv::Mat& curr_grey) {
    MotionEstimate result;
    deck_motion_ = {};
    last_pivot_ = -1;
    CV_Assert(prev_grey.type() == CV_8UC1 && curr_grey.type() == CV_8UC1);
    CV_Assert(prev_grey.size() == curr_grey.size());
    const int needed = options_.window_px + 4;
    if (prev_grey.cols < needed || prev_grey.rows < needed) return result;
    if (!normalise(prev_grey, norm_prev_) || !normalise(curr_grey, norm_curr_)) return result;

    detect_corners(norm_prev_);
    const int detected = int(corners_.size());
    if (detected < options_.min_support) return result;
    match(norm_prev_, norm_curr_);
    // Ours: a motion of half the search radius or more leaves the corners
    // that moved further than the radius out of reach (extreme shake at
    // 10 fps: 22 analysis px in one frame, at the edge of the 41x41 window;
    // bench/compare extreme-shake seed 3 frame 37 matched 45 of 200 corners,
    // confidence 0.165, 0.118 after the consistency check, just above the
    // 0.1 where a frame is held). Both searches again, moved by the median
    // of the first's vectors: the rest come in reach (176 of 200 there).
    // Kept only where more corners match, so a frame the first search
    // served as well is estimated as before.
    if (int(vectors_.size()) >= options_.min_support) {
        const cv::Point2d median = median_flow();
        const cv::Point offset(int(std::lround(median.x)), int(std::lround(median.y)));
        if (std::hypot(offset.x, offset.y) >= 0.5 * (options_.search_px / 2)) {
            std::swap(first_vectors_, vectors_);
            match(norm_prev_, norm_curr_, offset);
            if (vectors_.size() <= first_vectors_.size()) std::swap(first_vectors_, vectors_);
        }
    }
    const int n = int(vectors_.size());
    if (n < options_.min_support) return result;

    const cv::Point2d centre = frame_centre(prev_grey.size());
    deck_motion_ = median_and_pivot(prev_grey.size());
    RigidTransform motion = deck_motion_;
    if (options_.refine_robust) {
        // Ours: the median and the pivot angle use each vector along one
        // direction only, and the median vector is the motion of wherever
        // the median corner is; a Tukey fit of all the vectors, started
        // there (so the moving objects the median ignored stay outliers),
        // uses both components. Its residual scale is floored so that
        // Tukey's cut-off (4.685 sigma) is fit_tolerance_px, not the 1.2 px
        // of fit_rigid_robust's default floor: vectors are good to ~0.1 px,
        // and an object a pixel off the background must not share the fit.
        motion = fit_rigid_robust(vectors_, centre, deck_motion_, {}, options_.fit_iterations,
                                  options_.fit_tolerance_px / 4.685);
    }

    int support = 0;
    for (int i = 0; i < n; ++i)
        if (rigid_residual(vectors_, i, motion, centre) < options_.inlier_threshold_px) ++support;
    result.motion = motion;
    result.ok = support >= options_.min_support && std::isfinite(motion.dx_px) &&
                std::isfinite(motion.dy_px) && std::isfinite(motion.angle_rad);
    result.support = support;
    const double coverage = std::min(1.0, detected / (4.0 * options_.min_support));
    result.confidence = result.ok ? double(support) / detected * coverage : 0.0;
    if (!result.ok) result.motion = {};
    return result;
}

}  // namespace disstab
