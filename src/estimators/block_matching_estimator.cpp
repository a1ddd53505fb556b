// method=block, after "Digital Image Stabilization of Video", Mu, Boonmee,
// Zhao and Zhang (course deck): block matching with the MSE criterion,
// median of the block vectors, or a rigid fit weighted by match quality.
#include "estimators/block_matching_estimator.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <type_traits>

#include <opencv2/imgproc.hpp>

#include "frame/noise_level.hpp"
#include "util/parallel_for.hpp"

namespace disstab {

namespace {

/// Sum of squared differences of two n x n blocks. A plain loop over 8-bit
/// rows that the compiler vectorises, fully when the side is a compile-time
/// constant (Side = std::integral_constant<int, N>): the 16 and 8 of the
/// default block and its coarse level. cv::matchTemplate (TM_SQDIFF) per
/// block goes through a DFT, which does not pay at windows this small
/// (docs/performance.md has the measurements).
template <typename Side>
int block_ssd_side(const uchar* a, std::size_t a_step, const uchar* b, std::size_t b_step, Side n) {
    int sum = 0;
    for (int y = 0; y < n; ++y, a += a_step, b += b_step)
        for (int x = 0; x < n; ++x) {
            const int d = int(a[x]) - int(b[x]);
            sum += d * d;
        }
    return sum;
}

int block_ssd(const uchar* a, std::size_t a_step, const uchar* b, std::size_t b_step, int n) {
    if (n == 16) return block_ssd_side(a, a_step, b, b_step, std::integral_constant<int, 16>());
    if (n == 8) return block_ssd_side(a, a_step, b, b_step, std::integral_constant<int, 8>());
    return block_ssd_side(a, a_step, b, b_step, n);
}

}  // namespace

BlockMatchingEstimator::BlockMatchingEstimator(const BlockMatchingOptions& options)
    : options_(options) {
    // Bounds that keep the SSD of a block inside an int (64^2 * 255^2 < 2^31)
    // and the per-block SSD cache small.
    block_px_ = std::clamp(options_.block_size_px, 4, 64);
    range_px_ = std::clamp(options_.search_range_px, 1, 64);
}

void BlockMatchingEstimator::layout_blocks(cv::Size size) {
    layout_size_ = size;
    origins_.clear();
    // Origins such that the block displaced anywhere in -range..range stays in
    // the frame: no clipped windows, so every block has the same search.
    const int span_x = size.width - block_px_ - 2 * range_px_;
    const int span_y = size.height - block_px_ - 2 * range_px_;
    if (span_x < 0 || span_y < 0) return;
    const int max_blocks = std::max(1, options_.max_blocks);
    int stride = std::max(1, options_.block_stride_px);
    auto count = [&](int s) { return (span_x / s + 1) * (span_y / s + 1); };
    while (count(stride) > max_blocks) ++stride;
    const int nx = span_x / stride + 1, ny = span_y / stride + 1;
    // Centre the grid so that the unused margin is split evenly.
    const int x0 = range_px_ + (span_x - (nx - 1) * stride) / 2;
    const int y0 = range_px_ + (span_y - (ny - 1) * stride) / 2;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) origins_.emplace_back(x0 + i * stride, y0 + j * stride);
}

char BlockMatchingEstimator::match_block(const cv::Mat& prev, const cv::Mat& curr, int x, int y,
                                         double variance, double min_texture, int r, Match& match,
                                         std::vector<int>& cache) const {
    const int n = block_px_, side = 2 * r + 1;
    // The displacements that keep the block inside the current frame: all
    // of -r..r with the normal range (layout_blocks), fewer near the border
    // with the wide one.
    const int lo_x = std::max(-r, -x), hi_x = std::min(r, curr.cols - n - x);
    const int lo_y = std::max(-r, -y), hi_y = std::min(r, curr.rows - n - y);
    cache.assign(std::size_t(side) * side, -1);
    const uchar* block = prev.ptr(y) + x;
    auto ssd = [&](int dx, int dy) {
        int& cached = cache[std::size_t(dy + r) * side + (dx + r)];
        if (cached < 0)
            cached = block_ssd(block, prev.step, curr.ptr(y + dy) + x + dx, curr.step, n);
        return cached;
    };

    int best_dx = 0, best_dy = 0;
    if (options_.coarse_to_fine && n >= 8 && r >= 4) {
        // Coarse: the half-size block on the half-resolution level, range/2
        // (rounded up), clipped to that level's bounds.
        const int cn = n / 2, cr = (r + 1) / 2, cx = x / 2, cy = y / 2;
        const uchar* coarse_block = prev_coarse_.ptr(cy) + cx;
        int best = INT_MAX, cdx = 0, cdy = 0;
        for (int dy = std::max(-cr, -cy); dy <= std::min(cr, curr_coarse_.rows - cn - cy); ++dy)
            for (int dx = std::max(-cr, -cx); dx <= std::min(cr, curr_coarse_.cols - cn - cx);
                 ++dx) {
                const int s = block_ssd(coarse_block, prev_coarse_.step,
                                        curr_coarse_.ptr(cy + dy) + cx + dx, curr_coarse_.step, cn);
                if (s < best) {
                    best = s;
                    cdx = dx;
                    cdy = dy;
                }
            }
        // Fine: +-2 around the coarse vector covers its +-0.5 coarse pixel
        // quantisation and the blur of the level.
        best = INT_MAX;
        for (int dy = std::max(lo_y, 2 * cdy - 2); dy <= std::min(hi_y, 2 * cdy + 2); ++dy)
            for (int dx = std::max(lo_x, 2 * cdx - 2); dx <= std::min(hi_x, 2 * cdx + 2); ++dx) {
                const int s = ssd(dx, dy);
                if (s < best) {
                    best = s;
                    best_dx = dx;
                    best_dy = dy;
                }
            }
        // Descend to the local minimum in case the best of the window lies on
        // its edge (the coarse level was off by more than a pixel).
        for (int step = 0; step < 2 * side; ++step) {
            int next_dx = best_dx, next_dy = best_dy;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int tx = best_dx + dx, ty = best_dy + dy;
                    if (tx < lo_x || tx > hi_x || ty < lo_y || ty > hi_y) continue;
                    const int s = ssd(tx, ty);
                    if (s < best) {
                        best = s;
                        next_dx = tx;
                        next_dy = ty;
                    }
                }
            if (next_dx == best_dx && next_dy == best_dy) break;
            best_dx = next_dx;
            best_dy = next_dy;
        }
    } else {
        int best = INT_MAX;
        for (int dy = lo_y; dy <= hi_y; ++dy)
            for (int dx = lo_x; dx <= hi_x; ++dx) {
                const int s = ssd(dx, dy);
                if (s < best) {
                    best = s;
                    best_dx = dx;
                    best_dy = dy;
                }
            }
    }
    // A minimum on the edge of the range (or of the frame) is where the
    // search ran out, not a match: the true motion is (probably) beyond it,
    // and there is no +-1 for the parabola.
    if (best_dx <= lo_x || best_dx >= hi_x || best_dy <= lo_y || best_dy >= hi_y)
        return kBeyondRange;

    // Sub-pixel: a parabola through the MSE at -1, 0, +1 on each axis.
    const double area = double(n) * n;
    const double e0 = ssd(best_dx, best_dy);
    const double e_xm = ssd(best_dx - 1, best_dy), e_xp = ssd(best_dx + 1, best_dy);
    const double e_ym = ssd(best_dx, best_dy - 1), e_yp = ssd(best_dx, best_dy + 1);
    const double cx = e_xm - 2 * e0 + e_xp, cy = e_ym - 2 * e0 + e_yp;
    // MSE(d) ~ MSE(0) + G d^2 near the match, G the mean squared gradient
    // along that axis: a flat parabola on one axis is an edge, whose match
    // slides along it.
    const double min_curvature = 2.0 * min_texture * area;
    if (!(cx > min_curvature) || !(cy > min_curvature)) return kTooWeak;
    const double sx = 0.5 * (e_xm - e_xp) / cx, sy = 0.5 * (e_ym - e_yp) / cy;
    // The MSE at the parabolas' vertex: what the match leaves unexplained.
    const double vertex_ssd =
        e0 - (e_xm - e_xp) * (e_xm - e_xp) / (8 * cx) - (e_ym - e_yp) * (e_ym - e_yp) / (8 * cy);
    const double residual_mse = std::max(0.0, vertex_ssd) / area;

    match.centre_px = {x + (n - 1) * 0.5, y + (n - 1) * 0.5};
    match.motion_px = {best_dx + sx, best_dy + sy};
    // The deck weights each block by the inverse of its MSE. Relative to the
    // block's variance, so that contrast alone does not decide, and with a
    // floor of 5% of it, so that one near-perfect match cannot outweigh all
    // the others.
    match.weight = 1.0 / (residual_mse / variance + 0.05);
    return kMatched;
}

// Skip flat blocks before searching: they cost a full search and match
// anything equally well. Every block on its own, in parallel (threads),
// kept in grid order: the result does not depend on the split.
int BlockMatchingEstimator::match_blocks(const cv::Mat& prev_grey, const cv::Mat& curr_grey,
                                         double min_variance, double min_texture, int range_px) {
    const double area = double(block_px_) * block_px_;
    const int blocks = int(origins_.size());
    block_state_.assign(std::size_t(blocks), 0);
    block_match_.resize(std::size_t(blocks));
    parallel_for(
        cv::Range(0, blocks),
        [&](const cv::Range& range) {
            thread_local std::vector<int> cache;
            for (int b = range.start; b < range.end; ++b) {
                const cv::Point& o = origins_[b];
                double sum = 0, sum_sq = 0;
                for (int j = 0; j < block_px_; ++j) {
                    const uchar* row = prev_grey.ptr(o.y + j) + o.x;
                    for (int i = 0; i < block_px_; ++i) {
                        sum += row[i];
                        sum_sq += double(row[i]) * row[i];
                    }
                }
                const double variance = sum_sq / area - (sum / area) * (sum / area);
                if (!(variance >= min_variance)) continue;
                block_state_[b] = match_block(prev_grey, curr_grey, o.x, o.y, variance, min_texture,
                                              range_px, block_match_[b], cache);
            }
        },
        std::max(1, blocks / 16));
    int textured = 0;
    matches_.clear();
    clear_minima_ = 0;
    beyond_range_ = 0;
    for (int b = 0; b < blocks; ++b) {
        textured += block_state_[b] != kFlat;
        clear_minima_ += block_state_[b] == kMatched || block_state_[b] == kBeyondRange;
        beyond_range_ += block_state_[b] == kBeyondRange;
        if (block_state_[b] == kMatched) matches_.push_back(block_match_[b]);
    }
    return textured;
}

MotionEstimate BlockMatchingEstimator::estimate(const cv::Mat& prev_grey,
                                                const cv::Mat& curr_grey) {
    MotionEstimate result;
    CV_Assert(prev_grey.type() == CV_8UC1 && curr_grey.type() == CV_8UC1);
    CV_Assert(prev_grey.size() == curr_grey.size());
    if (prev_grey.size() != layout_size_) layout_blocks(prev_grey.size());
    if (origins_.empty()) return result;

    if (options_.coarse_to_fine) {
        cv::pyrDown(prev_grey, prev_coarse_);
        cv::pyrDown(curr_grey, curr_coarse_);
    }

    double min_variance = options_.min_block_variance, min_texture = options_.min_texture;
    int textured = match_blocks(prev_grey, curr_grey, min_variance, min_texture, range_px_);
    // A plain wall, sky or snow at low contrast passes the fixed gates in
    // a handful of blocks, yet its texture is well above the sensor
    // noise's and matches as well as any (0.07 px RMS at contrast 0.15,
    // docs/methods.md): such a frame is matched again with gates relative
    // to its noise. Frames with texture are matched as before, also when
    // their motion is beyond the search range (extreme shake).
    if (clear_minima_ < options_.weak_frame_blocks && options_.weak_texture_noise_ratio > 0) {
        const double sigma2 = std::pow(noise_sigma_grey(prev_grey), 2);
        const double weak_variance = std::min(
            options_.min_block_variance, std::max(options_.min_block_variance_floor,
                                                  options_.weak_variance_noise_ratio * sigma2));
        const double weak_texture = std::min(
            options_.min_texture,
            std::max(options_.min_texture_floor, options_.weak_texture_noise_ratio * sigma2));
        if (weak_variance < min_variance || weak_texture < min_texture) {
            min_variance = weak_variance;
            min_texture = weak_texture;
            textured = match_blocks(prev_grey, curr_grey, min_variance, min_texture, range_px_);
        }
    }
    // Extreme shake (15-25 px per frame at 640 wide, more between two
    // frames): when a good share of the clear minima sit on the edge of the
    // range, the motion is beyond it, and the frame is searched again over
    // wide_range_factor times the range, the coarse level over the whole of
    // it (+-30 analysis px at the defaults), then the same +-2 refinement at
    // analysis resolution. Only such frames pay for the wider search (about
    // 3.5x the matching cost at factor 2); the others are matched as before.
    const int wide_range = std::min(64, range_px_ * std::max(1, options_.wide_range_factor));
    if (wide_range > range_px_ && options_.wide_search_beyond_share > 0 && clear_minima_ > 0 &&
        beyond_range_ >= options_.wide_search_beyond_share * clear_minima_)
        textured = match_blocks(prev_grey, curr_grey, min_variance, min_texture, wide_range);
    const int n = int(matches_.size());
    if (n < std::max(3, options_.min_support)) return result;

    correspondences_.clear();
    std::vector<double> fx(n), fy(n), weights(n);
    for (int i = 0; i < n; ++i) {
        correspondences_.points.push_back(matches_[i].centre_px);
        correspondences_.flows.push_back(matches_[i].motion_px);
        fx[i] = matches_[i].motion_px.x;
        fy[i] = matches_[i].motion_px.y;
        weights[i] = matches_[i].weight;
    }
    const cv::Point2d centre = frame_centre(prev_grey.size());
    // The deck's global motion vector: the median of the block vectors,
    // which ignores blocks on a moving object while they are a minority.
    const RigidTransform median_motion{median_of(fx), median_of(fy), 0.0};
    // Rotation: a robust fit from the median, then the deck's weighted
    // fit (weights = match quality) on the blocks that agree with it.
    // The scale of the Tukey fit is annealed: capped at 1 px first (the
    // median is off by the rotation, several px at the corners, and by
    // a moving object), then at 0.5 and 0.25 px, so that an object moving
    // within ~2 px of the background is rejected, not averaged in.
    RigidTransform robust = median_motion;
    for (double cap_px : {1.0, 0.5, 0.25})
        robust = fit_rigid_robust(correspondences_, centre, robust, {}, 5, 0.25, cap_px);
    // Only blocks close to the robust fit enter the weighted one: blocks
    // straddling the edge of a moving object match a compromise between
    // the two motions, within a pixel of the background's, and bias it
    // (0.1 px at full resolution with a 1 px threshold, measured). The
    // floor is loosened where the matches themselves are noisier.
    std::vector<double> residuals(n);
    for (int i = 0; i < n; ++i) residuals[i] = rigid_residual(correspondences_, i, robust, centre);
    const double threshold =
        std::max(options_.fit_threshold_px, 3.0 * 1.4826 * median_of(residuals));
    std::vector<int> inliers;
    for (int i = 0; i < n; ++i)
        if (residuals[i] < threshold) inliers.push_back(i);
    const RigidTransform motion =
        int(inliers.size()) >= 3
            ? fit_rigid_least_squares(correspondences_, centre, weights, inliers)
            : robust;

    int support = 0;
    for (int i = 0; i < n; ++i)
        if (rigid_residual(correspondences_, i, motion, centre) < options_.inlier_threshold_px)
            ++support;

    result.motion = motion;
    result.support = support;
    result.ok = support >= options_.min_support;
    // Share of the textured blocks that agree (blocks without a usable match
    // count against it: beyond the search range, most have none), discounted
    // when there are few textured blocks at all, as kmeans does.
    const double coverage = std::min(1.0, textured / (4.0 * std::max(1, options_.min_support)));
    result.confidence = result.ok ? double(support) / textured * coverage : 0.0;
    if (!result.ok) result.motion = {};
    return result;
}

}  // namespace disstab
