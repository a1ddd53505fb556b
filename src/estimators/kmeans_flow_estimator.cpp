#include "estimators/kmeans_flow_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "estimators/gap_statistic.hpp"
#include "frame/noise_level.hpp"

namespace disstab {

KMeansFlowEstimator::KMeansFlowEstimator(const KMeansFlowOptions& options) : options_(options) {
    make_dis();
}

void KMeansFlowEstimator::make_dis() {
    if (options_.flow == DenseFlowKind::DIS || options_.flow == DenseFlowKind::DISFine) {
        dis_ = cv::DISOpticalFlow::create(options_.dis_preset);
        int finest = options_.dis_finest_scale;
        if (finest < 0 && options_.flow == DenseFlowKind::DISFine) finest = 1;
        if (finest >= 0) dis_->setFinestScale(finest);
    }
}

// OpenCV's DIS starts from the flow it is handed when that has the frame's
// size (the previous pair's flow), and its instance keeps more than that
// between calls: a restart (a cut, a seek) gets a new one and no flow, so
// that it estimates as a new estimator would.
void KMeansFlowEstimator::reset() {
    make_dis();
    flow_.release();
    sparse_dis_.reset();
}

namespace {

// cv::cornerMinEigenVal(img, dst, 5, 3) at one pixel at least 3 px from the
// border: 3x3 Sobel derivatives scaled by 1/(4 * 255 * 5), their products
// summed over the 5x5 block, min eigenvalue (a + c) - sqrt((a - c)^2 + b^2)
// with a, c half the diagonal. Only the grid points are sampled, so only
// they are computed (a fraction 1/64 of the frame); the sums are exact
// integers here, so the value matches OpenCV's float pipeline to ~1e-7.
float min_eigen_5x5(const cv::Mat& img, int x, int y) {
    std::int64_t sxx = 0, sxy = 0, syy = 0;
    const std::size_t step = img.step[0];
#if defined(__SSE2__)
    // The same integer sums in SSE2, exact whatever their order: each of
    // the seven rows' horizontal differences and smoothings over the eight
    // columns x-3..x+4 (16-bit lanes; only the first five are the block's),
    // then per block row the 3x3 Sobel pair and their products summed
    // pairwise into 32 bits (|dx|, |dy| <= 1020: 25 squares < 2^31).
    if (x + 7 <= img.cols) {  // the loads reach x + 6
        const __m128i zero = _mm_setzero_si128();
        auto bytes = [&](const uchar* p) {
            return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)), zero);
        };
        __m128i hx[7], hs[7];
        for (int k = 0; k < 7; ++k) {
            const uchar* r = img.ptr<uchar>(y - 3 + k) + x;
            const __m128i a = bytes(r - 3), c = bytes(r - 2), b = bytes(r - 1);
            hx[k] = _mm_sub_epi16(b, a);  // col(u+1) - col(u-1)
            hs[k] = _mm_add_epi16(_mm_add_epi16(a, b),
                                  _mm_add_epi16(c, c));  // col(u-1) + 2 col(u) + col(u+1)
        }
        const __m128i five = _mm_set_epi16(0, 0, 0, -1, -1, -1, -1, -1);
        __m128i axx = zero, axy = zero, ayy = zero;
        for (int k = 1; k <= 5; ++k) {
            const __m128i dx = _mm_and_si128(
                _mm_add_epi16(_mm_add_epi16(hx[k - 1], hx[k + 1]), _mm_add_epi16(hx[k], hx[k])),
                five);
            const __m128i dy = _mm_and_si128(_mm_sub_epi16(hs[k + 1], hs[k - 1]), five);
            axx = _mm_add_epi32(axx, _mm_madd_epi16(dx, dx));
            axy = _mm_add_epi32(axy, _mm_madd_epi16(dx, dy));
            ayy = _mm_add_epi32(ayy, _mm_madd_epi16(dy, dy));
        }
        alignas(16) std::int32_t lx[4], lxy[4], ly[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(lx), axx);
        _mm_store_si128(reinterpret_cast<__m128i*>(lxy), axy);
        _mm_store_si128(reinterpret_cast<__m128i*>(ly), ayy);
        for (int i = 0; i < 4; ++i) {
            sxx += lx[i];
            sxy += lxy[i];
            syy += ly[i];
        }
    } else
#endif
    {
        for (int v = y - 2; v <= y + 2; ++v) {
            const uchar* r = img.ptr<uchar>(v) + x;
            const uchar* up = r - step;
            const uchar* dn = r + step;
            for (int u = -2; u <= 2; ++u) {
                const int dx =
                    (up[u + 1] - up[u - 1]) + 2 * (r[u + 1] - r[u - 1]) + (dn[u + 1] - dn[u - 1]);
                const int dy =
                    (dn[u - 1] + 2 * dn[u] + dn[u + 1]) - (up[u - 1] + 2 * up[u] + up[u + 1]);
                sxx += dx * dx;
                sxy += dx * dy;
                syy += dy * dy;
            }
        }
    }
    constexpr double scale = 1.0 / (4.0 * 5.0 * 255.0);
    const double s2 = scale * scale;
    const double a = 0.5 * s2 * double(sxx), b = s2 * double(sxy), c = 0.5 * s2 * double(syy);
    return float((a + c) - std::sqrt((a - c) * (a - c) + b * b));
}

}  // namespace

// Keep flow vectors only where the previous frame has texture in both
// directions (minimum eigenvalue of the structure tensor): in flat areas
// Farneback's polynomial fit has nothing to hold on to and returns vectors
// pulled towards zero, which would bias the motion towards "no motion".
// A fixed gate is a fixed contrast, though: a plain wall, sky or snow at a
// sixth of the contrast passes it nowhere, yet its texture is well above
// the sensor noise's, and its flow is as good as any (0.06 px RMS at
// contrast 0.15, docs/methods.md). A frame where too few points pass is
// gated against its own noise instead.
void KMeansFlowEstimator::sample_flow(const cv::Mat& prev_grey, const cv::Mat& curr_grey) {
    // cornerMinEigenVal's units: the mean squared gradient in units of
    // (255 grey levels / 2 px)^2. Convert min_texture, given in
    // (grey levels / px)^2, to those units.
    const double to_eigen_units = std::pow(2.0 / 255.0, 2);
    float threshold = float(options_.min_texture * to_eigen_units);

    const int step = std::max(1, options_.grid_step_px);
    // The 5x5 block of 3x3 derivatives needs 3 px around each sample.
    const int border = std::max(3, options_.border_px);
    grid_texture_.clear();
    int passing = 0;
    for (int y = border; y < prev_grey.rows - border; y += step)
        for (int x = border; x < prev_grey.cols - border; x += step) {
            const float e = min_eigen_5x5(prev_grey, x, y);
            grid_texture_.push_back(e);
            if (e >= threshold) ++passing;
        }
    if (passing < options_.weak_frame_samples && options_.weak_texture_noise_ratio > 0) {
        const double sigma = noise_sigma_grey(prev_grey);
        const double gate =
            std::max(options_.min_texture_floor, options_.weak_texture_noise_ratio * sigma * sigma);
        threshold = std::min(threshold, float(gate * to_eigen_units));
    }

    samples_.clear();
    std::size_t k = 0;
    if (options_.flow == DenseFlowKind::DISSparse) {
        // The flow only where it is read: at the grid points that passed.
        sparse_points_.clear();
        for (int y = border; y < prev_grey.rows - border; y += step)
            for (int x = border; x < prev_grey.cols - border; x += step)
                if (grid_texture_[k++] >= threshold) sparse_points_.emplace_back(x, y);
        sparse_dis_.calc(prev_grey, curr_grey, sparse_points_, sparse_flows_);
        for (std::size_t i = 0; i < sparse_points_.size(); ++i) {
            const cv::Point2f f = sparse_flows_[i];
            if (!std::isfinite(f.x) || !std::isfinite(f.y)) continue;
            samples_.points.emplace_back(sparse_points_[i].x, sparse_points_[i].y);
            samples_.flows.emplace_back(f.x, f.y);
        }
        return;
    }
    for (int y = border; y < prev_grey.rows - border; y += step) {
        const cv::Point2f* f = flow_.ptr<cv::Point2f>(y);
        for (int x = border; x < prev_grey.cols - border; x += step) {
            if (!(grid_texture_[k++] >= threshold)) continue;
            if (!std::isfinite(f[x].x) || !std::isfinite(f[x].y)) continue;
            samples_.points.emplace_back(x, y);
            samples_.flows.emplace_back(f[x].x, f[x].y);
        }
    }
}

// Cluster the flow vectors after removing the rotation found by a robust
// global fit. Without that, a rotating camera spreads the background's
// vectors along a line (each position moves differently) and K-means splits
// it; what remains is a translation per independently moving part of the
// scene, which is what "the largest cluster is the camera" assumes.
std::vector<int> KMeansFlowEstimator::largest_cluster(const RigidTransform& global,
                                                      const cv::Point2d& centre,
                                                      RigidTransform& start) {
    const int n = int(samples_.size());
    const RigidMapping rotation_only(RigidTransform{0, 0, global.angle_rad}, centre);
    compensated_.create(n, 2, CV_32F);
    for (int i = 0; i < n; ++i) {
        const cv::Point2d p = samples_.points[i];
        const cv::Point2d rotational = rotation_only(p) - p;
        compensated_.at<float>(i, 0) = float(samples_.flows[i].x - rotational.x);
        compensated_.at<float>(i, 1) = float(samples_.flows[i].y - rotational.y);
    }

    // The gap statistic on an evenly strided subsample keeps its cost bounded
    // (B reference sets x k_max K-means runs); the paper's initial number of
    // clusters sqrt(n/2) bounds k from above.
    const int stride = std::max(1, n / std::max(1, options_.gap_sample_size));
    gap_data_.create((n + stride - 1) / stride, 2, CV_32F);
    for (int i = 0, j = 0; i < n; i += stride, ++j) compensated_.row(i).copyTo(gap_data_.row(j));

    GapOptions gap;
    gap.min_clusters = options_.min_clusters;
    gap.max_clusters = std::min(options_.max_clusters, int(std::ceil(std::sqrt(n / 2.0))));
    gap.reference_sets = options_.reference_sets;
    gap.reference = options_.gap_reference;
    gap.seed = options_.seed;
    const int k = choose_cluster_count(gap_data_, gap).clusters;
    last_clusters_ = k;

    std::vector<int> members;
    if (k <= 1) {
        members.resize(n);
        std::iota(members.begin(), members.end(), 0);
        return members;
    }
    {
        cv::RNG& rng = cv::theRNG();
        const std::uint64_t saved = rng.state;
        rng.state = options_.seed;
        within_dispersion(compensated_, k, 2, labels_);
        rng.state = saved;
    }
    std::vector<std::vector<int>> clusters(k);
    for (int i = 0; i < n; ++i) clusters[labels_.at<int>(i)].push_back(i);
    int best = 0;
    if (!options_.choose_by_support) {
        // The paper's rule: the cluster with the most members.
        for (int c = 1; c < k; ++c)
            if (clusters[c].size() > clusters[best].size()) best = c;
        return clusters[best];
    }
    // Each cluster proposes a rigid motion; the one that explains the most
    // vectors of the whole field wins. Where the rotation removal above was
    // imperfect, K-means can split the background in two; each half still
    // proposes the background's motion, and the background then wins over a
    // large moving object, which "most members" alone would not guarantee.
    int best_support = -1;
    for (int c = 0; c < k; ++c) {
        if (int(clusters[c].size()) < 3) continue;
        const RigidTransform t = fit_rigid_robust(samples_, centre, global, clusters[c], 3, 0.25);
        const RigidMapping map(t, centre);
        inliers_.clear();
        for (int i = 0; i < n; ++i)
            if (map.residual(samples_, i) < options_.inlier_threshold_px) inliers_.push_back(i);
        const int support = int(inliers_.size());
        if (support > best_support) {
            best_support = support;
            best = c;
            start = t;
            members = inliers_;
        }
    }
    if (int(members.size()) < 3) members = clusters[best];
    return members;
}

// The dense flow is smooth by construction (a window of 15 px), so near an
// object's border its vectors mix the two motions, and DIS's patch flow is
// quantised; pyramidal Lucas-Kanade on the camera cluster's own points,
// started at the positions the fitted motion predicts, measures each of
// them locally to a few hundredths of a pixel. The fit is then redone on
// those measurements, with the same robust weights.
RigidTransform KMeansFlowEstimator::refine_with_lk(const cv::Mat& prev, const cv::Mat& curr,
                                                   const RigidTransform& motion,
                                                   const std::vector<int>& members,
                                                   const cv::Point2d& centre) {
    const int max_points = std::max(8, options_.lk_points);
    const int stride = std::max(1, int(members.size()) / max_points);
    lk_prev_.clear();
    lk_next_.clear();
    const RigidMapping map(motion, centre);
    for (std::size_t k = 0; k < members.size(); k += stride) {
        const cv::Point2d p = samples_.points[members[k]];
        lk_prev_.emplace_back(float(p.x), float(p.y));
        const cv::Point2d q = map(p);
        lk_next_.emplace_back(float(q.x), float(q.y));
    }
    if (lk_prev_.size() < 8) return motion;
    cv::calcOpticalFlowPyrLK(
        prev, curr, lk_prev_, lk_next_, lk_status_, lk_error_,
        cv::Size(options_.lk_window_px, options_.lk_window_px), std::max(0, options_.lk_levels),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01),
        cv::OPTFLOW_USE_INITIAL_FLOW);
    lk_tracks_.clear();
    for (std::size_t i = 0; i < lk_prev_.size(); ++i) {
        if (!lk_status_[i]) continue;
        const cv::Point2d p(lk_prev_[i].x, lk_prev_[i].y);
        const cv::Point2d f(lk_next_[i].x - p.x, lk_next_[i].y - p.y);
        if (!std::isfinite(f.x) || !std::isfinite(f.y)) continue;
        lk_tracks_.points.push_back(p);
        lk_tracks_.flows.push_back(f);
    }
    if (lk_tracks_.size() < 8) return motion;
    return fit_rigid_robust(lk_tracks_, centre, motion, {}, 5, 0.1, 0.25);
}

MotionEstimate KMeansFlowEstimator::estimate(const cv::Mat& prev_grey, const cv::Mat& curr_grey) {
    MotionEstimate result;
    CV_Assert(prev_grey.type() == CV_8UC1 && curr_grey.type() == CV_8UC1);
    CV_Assert(prev_grey.size() == curr_grey.size());
    const int margin = 2 * std::max(0, options_.border_px) + 2;
    if (prev_grey.cols < margin || prev_grey.rows < margin) return result;

    const FarnebackOptions& fb = options_.farneback;
    // Flow from prev to curr: prev(p) ~ curr(p + flow(p)), the direction of
    // the motion convention.
    if (dis_) {
        // DIS with spatial propagation walks each of its stripes in order;
        // OpenCV 4.6 fixes their number (8) whatever its thread count, so the
        // flow does not depend on it (tests/core/util/test_parallel.cpp).
        // OpenCV 4.6's DIS crashes when the frame size changes and the flow
        // passed in (the previous frame's, its initial guess) has the new
        // size: a new size gets a new instance.
        if (prev_grey.size() != dis_size_) {
            make_dis();
            flow_.release();
            dis_size_ = prev_grey.size();
        }
        dis_->calc(prev_grey, curr_grey, flow_);
    } else if (options_.flow != DenseFlowKind::DISSparse)
        cv::calcOpticalFlowFarneback(prev_grey, curr_grey, flow_, fb.pyr_scale, fb.levels,
                                     fb.window_px, fb.iterations, fb.poly_n, fb.poly_sigma, 0);
    sample_flow(prev_grey, curr_grey);
    const int n = int(samples_.size());
    if (n < options_.min_support) return result;

    const cv::Point2d centre = frame_centre(prev_grey.size());
    std::vector<double> fx(n), fy(n);
    for (int i = 0; i < n; ++i) {
        fx[i] = samples_.flows[i].x;
        fy[i] = samples_.flows[i].y;
    }
    // Robust global fit from the median translation: the rotation it finds
    // compensates the vectors before clustering (and the median baseline).
    const RigidTransform median_start{median_of(fx), median_of(fy), 0.0};
    const RigidTransform global = fit_rigid_robust(samples_, centre, median_start, {}, 5, 0.25);

    RigidTransform motion;
    last_clusters_ = 0;
    switch (options_.aggregation) {
        case FlowAggregation::Median: {
            const RigidMapping rotation_only(RigidTransform{0, 0, global.angle_rad}, centre);
            for (int i = 0; i < n; ++i) {
                const cv::Point2d p = samples_.points[i];
                const cv::Point2d rotational = rotation_only(p) - p;
                fx[i] = samples_.flows[i].x - rotational.x;
                fy[i] = samples_.flows[i].y - rotational.y;
            }
            motion = {median_of(fx), median_of(fy), global.angle_rad};
            break;
        }
        case FlowAggregation::LeastSquaresAll:
            motion = fit_rigid_least_squares(samples_, centre);
            break;
        case FlowAggregation::LargestCluster: {
            RigidTransform start = global;
            const std::vector<int> members = largest_cluster(global, centre, start);
            motion = options_.robust_fit
                         ? fit_rigid_robust(samples_, centre, start, members, 5, 0.25, 0.25)
                         : fit_rigid_least_squares(samples_, centre, {}, members);
            if (options_.refine_lk)
                motion = refine_with_lk(prev_grey, curr_grey, motion, members, centre);
            break;
        }
    }

    int support = 0;
    const RigidMapping map(motion, centre);
    for (int i = 0; i < n; ++i)
        if (map.residual(samples_, i) < options_.inlier_threshold_px) ++support;

    result.motion = motion;
    result.ok = support >= options_.min_support;
    result.support = support;
    result.clusters = last_clusters_;
    // Share of the textured samples that agree, discounted when there are few
    // of them at all (a mostly flat frame is a weak witness).
    const double coverage = std::min(1.0, n / (4.0 * options_.min_support));
    result.confidence = result.ok ? double(support) / n * coverage : 0.0;
    if (result.ok) result.confidence *= aligned_similarity(prev_grey, curr_grey, motion, centre);
    if (!result.ok) result.motion = {};
    return result;
}

// Support alone cannot tell a real motion from chance: a dense flow is
// smooth by construction, so between two unrelated frames (pure noise, a
// hard cut) a rigid motion still "agrees" with a fifth of the vectors. The
// previous frame moved by the estimate must look like the current one: the
// normalised cross-correlation of the two (invariant to gain and offset, so
// a flash passes) scales the confidence down only below
// min_aligned_correlation, which real consecutive frames stay far above.
double KMeansFlowEstimator::aligned_similarity(const cv::Mat& prev, const cv::Mat& curr,
                                               const RigidTransform& motion,
                                               const cv::Point2d& centre) const {
    if (options_.min_aligned_correlation <= 0) return 1.0;
    // On a 4-pixel grid of the current frame, inside the part both frames
    // cover: each point q against prev at p = motion^-1(q), bilinear. A
    // sixteenth of the pixels, and no warped copy of the frame: a small
    // fraction of the cost of a whole-frame warp and cv::matchTemplate.
    const double cs = std::cos(motion.angle_rad), sn = std::sin(motion.angle_rad);
    const int step = 4;
    const int mx = int(std::ceil(std::fabs(motion.dx_px))) + options_.border_px;
    const int my = int(std::ceil(std::fabs(motion.dy_px))) + options_.border_px;
    const int spin = int(std::ceil(std::fabs(motion.angle_rad) * 0.5 * (prev.cols + prev.rows)));
    const int x0 = mx + spin, y0 = my + spin, x1 = prev.cols - 1 - x0, y1 = prev.rows - 1 - y0;
    if (x1 - x0 < 16 || y1 - y0 < 16) return 1.0;  // nothing left to compare: no say
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    int n = 0;
    for (int y = y0; y <= y1; y += step) {
        const uchar* c = curr.ptr<uchar>(y);
        for (int x = x0; x <= x1; x += step) {
            // p = R^T (q - c - t) + c
            const double qx = x - centre.x - motion.dx_px, qy = y - centre.y - motion.dy_px;
            const double px = cs * qx + sn * qy + centre.x, py = -sn * qx + cs * qy + centre.y;
            const int ix = int(std::floor(px)), iy = int(std::floor(py));
            if (ix < 0 || iy < 0 || ix + 1 >= prev.cols || iy + 1 >= prev.rows) continue;
            const double fx = px - ix, fy = py - iy;
            const uchar* r0 = prev.ptr<uchar>(iy) + ix;
            const uchar* r1 = prev.ptr<uchar>(iy + 1) + ix;
            const double a =
                (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
            const double b = c[x];
            sa += a;
            sb += b;
            saa += a * a;
            sbb += b * b;
            sab += a * b;
            ++n;
        }
    }
    if (n < 16) return 1.0;
    const double va = saa - sa * sa / n, vb = sbb - sb * sb / n, cov = sab - sa * sb / n;
    if (va <= 1e-9 * n || vb <= 1e-9 * n) return 0.0;  // a flat region: no evidence of this motion
    const double ncc = cov / std::sqrt(va * vb);
    return std::clamp(ncc / options_.min_aligned_correlation, 0.0, 1.0);
}

}  // namespace disstab
