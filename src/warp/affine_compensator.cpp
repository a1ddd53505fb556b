#include "warp/affine_compensator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>
#include <vector>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#endif

#include <opencv2/imgproc.hpp>

#include "util/cpu_dispatch.hpp"
#include "util/parallel_for.hpp"

namespace disstab {

// A plane pixel (u, v) covers full-resolution pixels sx*u .. sx*u + sx - 1,
// so its centre sits at x = sx*u + (sx - 1)/2 (pixel centres at integers).
// P maps plane to full-resolution coordinates; the plane transform of a
// full-resolution transform A is then P^-1 A P.
static cv::Matx23d to_plane(const cv::Matx23d& a, PlaneGeometry geometry) {
    const double sx = geometry.subsample_x, sy = geometry.subsample_y;
    const double ox = (sx - 1) * 0.5, oy = (sy - 1) * 0.5;
    // full = P plane:  x = sx u + ox.  plane = P^-1 full: u = (x - ox) / sx.
    // m = P^-1 A P:    u' = (a00 (sx u + ox) + a01 (sy v + oy) + a02 - ox) / sx.
    return {
        a(0, 0),           a(0, 1) * sy / sx, (a(0, 0) * ox + a(0, 1) * oy + a(0, 2) - ox) / sx,
        a(1, 0) * sx / sy, a(1, 1),           (a(1, 0) * ox + a(1, 1) * oy + a(1, 2) - oy) / sy};
}

cv::Matx23d plane_inverse_map(const RigidTransform& correction, cv::Size full_size,
                              PlaneGeometry geometry) {
    return to_plane(to_matrix(inverse(correction), frame_centre(full_size)), geometry);
}

cv::Matx23d plane_inverse_map(const ZoomedTransform& correction, cv::Size full_size,
                              PlaneGeometry geometry) {
    if (correction.zoom == 1.0) return plane_inverse_map(correction.rigid, full_size, geometry);
    return to_plane(to_matrix(inverse(correction), frame_centre(full_size)), geometry);
}

void coverage_mask(const ZoomedTransform& correction, cv::Size full_size, PlaneGeometry geometry,
                   cv::Size plane_size, cv::Mat& mask) {
    if (correction.is_identity()) {
        mask.create(plane_size, CV_8UC1);
        mask.setTo(255);
        return;
    }
    const cv::Mat ones(plane_size, CV_8UC1, cv::Scalar(255));
    mask.create(plane_size, CV_8UC1);
    cv::warpAffine(ones, mask, cv::Mat(plane_inverse_map(correction, full_size, geometry)),
                   plane_size, cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                   cv::Scalar(0));
}

namespace {

// The pure-translation fast path (motion-model=translation, and any frame
// whose correction has no rotation or zoom): bilinear with one pair of
// fractional weights for the whole plane, computed exactly as cv::warpAffine
// does (coordinates in 1/1024 px rounded to 1/32 px, weights the products
// of (32 - f) and f, (sum + 1/2) >> 10), so the result is bit-identical to
// the general path (a test checks it) at a fraction of its cost.
struct Shift {
    int ix, iy;  // integer part of the source offset
    int fx, fy;  // fraction, 1/32 px
};

Shift shift_of(double tx, double ty) {
    // warpAffine: X = round(M02 * 1024) + 16, then >> 5 -> 1/32 px.
    const int x = cvRound(tx * 1024) + 16, y = cvRound(ty * 1024) + 16;
    return {x >> 10, y >> 10, (x >> 5) & 31, (y >> 5) & 31};
}

// One output row from source rows a (sy) and b (sy + 1), `bytes` bytes
// starting at source byte offset 0 of a/b, cn bytes per pixel.
DISSTAB_AVX2_CLONES
void blend_row(const uchar* a, const uchar* b, uchar* out, int bytes, int cn, int fx, int fy) {
    const unsigned wa = 32 - fx, wb = fx, wc = 32 - fy, wd = fy;
    for (int i = 0; i < bytes; ++i) {
        const unsigned h0 = wa * a[i] + wb * a[i + cn];
        const unsigned h1 = wa * b[i] + wb * b[i + cn];
        out[i] = uchar((wc * h0 + wd * h1 + 512) >> 10);
    }
}

DISSTAB_AVX2_CLONES
void blend_row_x(const uchar* a, uchar* out, int bytes, int cn, int fx) {
    const unsigned wa = 32 - fx, wb = fx;
    for (int i = 0; i < bytes; ++i) out[i] = uchar((32 * (wa * a[i] + wb * a[i + cn]) + 512) >> 10);
}

DISSTAB_AVX2_CLONES
void blend_row_y(const uchar* a, const uchar* b, uchar* out, int bytes, int fy) {
    const unsigned wc = 32 - fy, wd = fy;
    for (int i = 0; i < bytes; ++i) out[i] = uchar((32 * (wc * a[i] + wd * b[i]) + 512) >> 10);
}

// One output pixel whose source taps (sx, sy) .. (sx + 1, sy + 1) may lie
// outside the plane, as cv::remap's bilinear path treats it: constant
// border: all four outside gives the border value, else outside taps are
// the border value; replicate / reflect-101: the taps are moved inside.
void edge_sample(const cv::Mat& src, int sx, int sy, int fx, int fy, int mode, const uchar* cval,
                 uchar* o) {
    const int w = src.cols, h = src.rows, cn = src.channels();
    if (mode == cv::BORDER_CONSTANT && (sx >= w || sx + 1 < 0 || sy >= h || sy + 1 < 0)) {
        for (int k = 0; k < cn; ++k) o[k] = cval[k];
        return;
    }
    int xs[2], ys[2];
    for (int d = 0; d < 2; ++d) {
        if (mode == cv::BORDER_REPLICATE) {
            xs[d] = std::clamp(sx + d, 0, w - 1);
            ys[d] = std::clamp(sy + d, 0, h - 1);
        } else {
            xs[d] = cv::borderInterpolate(sx + d, w, mode);
            ys[d] = cv::borderInterpolate(sy + d, h, mode);
        }
    }
    const uchar* tap[4];
    for (int t = 0; t < 4; ++t) {
        const int tx = xs[t & 1], ty = ys[t >> 1];
        tap[t] = tx >= 0 && ty >= 0 ? src.ptr<uchar>(ty) + std::ptrdiff_t(tx) * cn : cval;
    }
    const int wts[4] = {(32 - fx) * (32 - fy), fx * (32 - fy), (32 - fx) * fy, fx * fy};
    for (int k = 0; k < cn; ++k) {
        const int v =
            wts[0] * tap[0][k] + wts[1] * tap[1][k] + wts[2] * tap[2][k] + wts[3] * tap[3][k];
        o[k] = uchar((v + 512) >> 10);
    }
}

class TranslateBody final : public cv::ParallelLoopBody {
public:
    TranslateBody(const cv::Mat& src, cv::Mat& dst, Shift sh, int mode, const cv::Scalar& border)
        : src_(src), dst_(dst), sh_(sh), mode_(mode), cn_(src.channels()) {
        for (int k = 0; k < 4; ++k) cval_[k] = cv::saturate_cast<uchar>(border[k]);
    }

    void operator()(const cv::Range& rows) const override {
        const int w = src_.cols, h = src_.rows, cn = cn_;
        // Output columns whose two source columns are both inside.
        const int x_lo = std::max(0, -sh_.ix), x_hi = std::min(w - 1, w - 2 - sh_.ix);  // inclusive
        for (int y = rows.start; y < rows.end; ++y) {
            uchar* out = dst_.ptr<uchar>(y);
            const int sy = y + sh_.iy;
            if (sy >= 0 && sy <= h - 2 && x_lo <= x_hi) {
                const uchar* a = src_.ptr<uchar>(sy) + std::ptrdiff_t(x_lo + sh_.ix) * cn;
                const uchar* b = a + src_.step[0];
                uchar* o = out + std::ptrdiff_t(x_lo) * cn;
                const int bytes = (x_hi - x_lo + 1) * cn;
                if (sh_.fx == 0 && sh_.fy == 0)
                    std::memcpy(o, a, std::size_t(bytes));
                else if (sh_.fy == 0)
                    blend_row_x(a, o, bytes, cn, sh_.fx);
                else if (sh_.fx == 0)
                    blend_row_y(a, b, o, bytes, sh_.fy);
                else
                    blend_row(a, b, o, bytes, cn, sh_.fx, sh_.fy);
                edge_pixels(y, 0, x_lo);
                edge_pixels(y, x_hi + 1, w);
            } else {
                edge_pixels(y, 0, w);
            }
        }
    }

private:
    void edge_pixels(int y, int x_begin, int x_end) const {
        uchar* out = dst_.ptr<uchar>(y);
        for (int x = x_begin; x < x_end; ++x)
            edge_sample(src_, x + sh_.ix, y + sh_.iy, sh_.fx, sh_.fy, mode_, cval_,
                        out + std::ptrdiff_t(x) * cn_);
    }

    const cv::Mat& src_;
    cv::Mat& dst_;
    Shift sh_;
    int mode_, cn_;
    uchar cval_[4];
};

// The general (rotation, zoom) warp of a one-channel plane: cv::warpAffine's
// fixed-point coordinates (per column M00 x and M10 x in 1/1024 px, per row
// M01 y + M02 and M11 y + M12, rounded, + 1/64 px, then 1/32 px) and its
// bilinear weights, so the result is bit-identical to it (a test checks it).
// OpenCV builds a coordinate map per block and remaps it, one pixel at a
// time; here eight pixels go at once, their taps fetched with two AVX2
// gathers. I420's three planes, NV12's luma and GRAY8 take this path.
#if defined(__GNUC__) && defined(__x86_64__)
// Eight pixels of AffineC1Body's row whose taps are all inside (the caller
// has made sure), as 32-bit values 0..255: cv::warpAffine's fixed-point
// coordinates and weights, the taps fetched with two gathers.
__attribute__((target("avx2"), always_inline)) inline __m256i bilinear8_avx2(
    const uchar* base, std::ptrdiff_t step, const int* adelta, const int* bdelta, __m256i vx0,
    __m256i vy0) {
    const __m256i m31 = _mm256_set1_epi32(31), c32 = _mm256_set1_epi32(32),
                  c512 = _mm256_set1_epi32(512);
    // a lane's bytes 0 and 1 (the taps at sx and sx + 1) as two 16-bit words
    const __m256i spread =
        _mm256_setr_epi8(0, -1, 1, -1, 4, -1, 5, -1, 8, -1, 9, -1, 12, -1, 13, -1, 0, -1, 1, -1, 4,
                         -1, 5, -1, 8, -1, 9, -1, 12, -1, 13, -1);
    const __m256i X = _mm256_srai_epi32(
        _mm256_add_epi32(vx0, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(adelta))), 5);
    const __m256i Y = _mm256_srai_epi32(
        _mm256_add_epi32(vy0, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bdelta))), 5);
    const __m256i sx = _mm256_srai_epi32(X, 5), sy = _mm256_srai_epi32(Y, 5);
    const __m256i fx = _mm256_and_si256(X, m31), fy = _mm256_and_si256(Y, m31);
    const __m256i off = _mm256_add_epi32(_mm256_mullo_epi32(sy, _mm256_set1_epi32(int(step))), sx);
    const __m256i g0 = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base), off, 1);
    const __m256i g1 = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base + step), off, 1);
    // (a, b) and (c, d) as 16-bit pairs, times (32 - fx, fx) pairwise
    const __m256i wx = _mm256_or_si256(_mm256_sub_epi32(c32, fx), _mm256_slli_epi32(fx, 16));
    const __m256i ab = _mm256_shuffle_epi8(g0, spread);
    const __m256i cd = _mm256_shuffle_epi8(g1, spread);
    const __m256i h0 = _mm256_madd_epi16(ab, wx), h1 = _mm256_madd_epi16(cd, wx);  // <= 8160
    const __m256i wy = _mm256_or_si256(_mm256_sub_epi32(c32, fy), _mm256_slli_epi32(fy, 16));
    const __m256i v = _mm256_madd_epi16(_mm256_or_si256(h0, _mm256_slli_epi32(h1, 16)), wy);
    return _mm256_srli_epi32(_mm256_add_epi32(v, c512), 10);
}
#endif

class AffineC1Body final : public cv::ParallelLoopBody {
public:
    AffineC1Body(const cv::Mat& src, cv::Mat& dst, const cv::Matx23d& m, int mode,
                 const cv::Scalar& border, const int* adelta, const int* bdelta, cv::Point origin)
        : src_(src),
          dst_(dst),
          m_(m),
          mode_(mode),
          first_col_(origin.x),
          first_row_(origin.y),
          adelta_(adelta),
          bdelta_(bdelta) {
        for (int k = 0; k < 4; ++k) cval_[k] = cv::saturate_cast<uchar>(border[k]);
    }

    void operator()(const cv::Range& rows) const override {
        for (int y = rows.start; y < rows.end; ++y) {
            const int yo = y + first_row_;  // the row in the output frame's coordinates
            const int x0 = cvRound((m_(0, 1) * yo + m_(0, 2)) * 1024) + 16;
            const int y0 = cvRound((m_(1, 1) * yo + m_(1, 2)) * 1024) + 16;
            uchar* out = dst_.ptr<uchar>(y);
            int x = 0;
#if defined(__GNUC__) && defined(__x86_64__)
            if (__builtin_cpu_supports("avx2")) x = row_avx2(x0, y0, inner_columns(yo), out);
#endif
            for (; x < dst_.cols; ++x) pixel(x0, y0, x, out);
        }
    }

private:
    void pixel(int x0, int y0, int x, uchar* out) const {
        const int X = (x0 + adelta_[x]) >> 5, Y = (y0 + bdelta_[x]) >> 5;
        const int sx = std::clamp(X >> 5, -32768, 32767), sy = std::clamp(Y >> 5, -32768, 32767);
        const int fx = X & 31, fy = Y & 31;
        if (unsigned(sx) < unsigned(src_.cols - 1) && unsigned(sy) < unsigned(src_.rows - 1)) {
            const uchar* a = src_.ptr<uchar>(sy) + sx;
            const uchar* b = a + src_.step[0];
            const int v =
                (32 - fy) * ((32 - fx) * a[0] + fx * a[1]) + fy * ((32 - fx) * b[0] + fx * b[1]);
            out[x] = uchar((v + 512) >> 10);
        } else {
            edge_sample(src_, sx, sy, fx, fy, mode_, cval_, out + x);
        }
    }

    // The columns [first, last] of output row yo whose taps are all inside
    // by the test of row_avx2 (inside, and safe to read 4 bytes), found on
    // the exact affine map: the source column of x is floor(u(x) + 1/64)
    // for u = M00 x + M01 y + M02, to within 1/1024 px (cv::warpAffine's
    // fixed point), so u in [0.05, W - 3.05] and v in [0.05, H - 1.05]
    // pass it; one column less at each end for the rounding of this
    // solution. There the blocks need no test.
    std::pair<int, int> inner_columns(int yo) const {
        double lo = 0.0, hi = double(dst_.cols - 1);
        const auto limit = [&](double a, double c, double min_v, double max_v) {
            // min_v <= a x + c <= max_v
            if (a == 0.0) {
                if (!(c >= min_v && c <= max_v)) hi = -1.0;
                return;
            }
            double x_min = (min_v - c) / a, x_max = (max_v - c) / a;
            if (!std::isfinite(x_min) || !std::isfinite(x_max)) {
                hi = -1.0;  // no test skipped
                return;
            }
            if (a < 0) std::swap(x_min, x_max);
            lo = std::max(lo, x_min);
            hi = std::min(hi, x_max);
        };
        const double x_off = double(first_col_);
        limit(m_(0, 0), m_(0, 0) * x_off + m_(0, 1) * yo + m_(0, 2), 0.05, src_.cols - 3.05);
        limit(m_(1, 0), m_(1, 0) * x_off + m_(1, 1) * yo + m_(1, 2), 0.05, src_.rows - 1.05);
        if (!(lo <= hi)) return {1, 0};
        return {int(std::ceil(lo)) + 1, int(std::floor(hi)) - 1};
    }

#if defined(__GNUC__) && defined(__x86_64__)
    // Blocks of 8 pixels whose taps are all inside; returns where it stopped
    // (the caller finishes the row, and does the blocks it skipped...
    // it skips none: a block with an edge pixel is done pixel by pixel).
    // Blocks within `inner` (inner_columns) skip the test.
    __attribute__((target("avx2"))) int row_avx2(int x0, int y0, std::pair<int, int> inner,
                                                 uchar* out) const {
        const int w = dst_.cols;
        const int sw = src_.cols, sh = src_.rows;
        const std::ptrdiff_t step = std::ptrdiff_t(src_.step[0]);
        if (std::ptrdiff_t(sh) * step > (std::ptrdiff_t(1) << 31) - 64)
            return 0;  // 32-bit gather offsets
        const uchar* base = src_.ptr<uchar>(0);
        const __m256i vx0 = _mm256_set1_epi32(x0), vy0 = _mm256_set1_epi32(y0);
        const __m256i minus1 = _mm256_set1_epi32(-1);
        const __m256i xmax = _mm256_set1_epi32(sw - 1), ymax = _mm256_set1_epi32(sh - 1);
        // a 32-bit load at (sx, sy + 1) reads sx + 3: past the plane's last byte only on its last row
        const __m256i xsafe = _mm256_set1_epi32(sw - 3), ysafe = _mm256_set1_epi32(sh - 2);
        const __m256i pick =
            _mm256_setr_epi8(0, 4, 8, 12, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, 4, 8,
                             12, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
        int x = 0;
        for (; x + 8 <= w; x += 8) {
            if (x + 16 <= w && x >= inner.first && x + 15 <= inner.second) {
                // Two blocks inside: packed to sixteen bytes, one store.
                const __m256i v0 = bilinear8_avx2(base, step, adelta_ + x, bdelta_ + x, vx0, vy0);
                const __m256i v1 =
                    bilinear8_avx2(base, step, adelta_ + x + 8, bdelta_ + x + 8, vx0, vy0);
                // 16-bit words: v0[0..3] v1[0..3] | v0[4..7] v1[4..7] -> in order
                const __m256i w16 =
                    _mm256_permute4x64_epi64(_mm256_packus_epi32(v0, v1), _MM_SHUFFLE(3, 1, 2, 0));
                // bytes: v0 twice | v1 twice -> v0 v1 in the low half
                const __m256i b8 = _mm256_permute4x64_epi64(_mm256_packus_epi16(w16, w16),
                                                            _MM_SHUFFLE(3, 1, 2, 0));
                _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), _mm256_castsi256_si128(b8));
                x += 8;
                continue;
            }
            if (x < inner.first || x + 7 > inner.second) {
                const __m256i X = _mm256_srai_epi32(
                    _mm256_add_epi32(
                        vx0, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(adelta_ + x))),
                    5);
                const __m256i Y = _mm256_srai_epi32(
                    _mm256_add_epi32(
                        vy0, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bdelta_ + x))),
                    5);
                const __m256i sx = _mm256_srai_epi32(X, 5), sy = _mm256_srai_epi32(Y, 5);
                // inside: -1 < sx < sw - 1 and -1 < sy < sh - 1; safe: sx < sw - 3 or sy < sh - 2
                const __m256i inside = _mm256_and_si256(
                    _mm256_and_si256(_mm256_cmpgt_epi32(sx, minus1), _mm256_cmpgt_epi32(xmax, sx)),
                    _mm256_and_si256(_mm256_cmpgt_epi32(sy, minus1), _mm256_cmpgt_epi32(ymax, sy)));
                const __m256i safe =
                    _mm256_or_si256(_mm256_cmpgt_epi32(xsafe, sx), _mm256_cmpgt_epi32(ysafe, sy));
                if (_mm256_movemask_epi8(_mm256_and_si256(inside, safe)) != -1) {
                    for (int k = x; k < x + 8; ++k) pixel(x0, y0, k, out);
                    continue;
                }
            }
            const __m256i r = _mm256_shuffle_epi8(
                bilinear8_avx2(base, step, adelta_ + x, bdelta_ + x, vx0, vy0), pick);
            const std::uint32_t lo = std::uint32_t(_mm_cvtsi128_si32(_mm256_castsi256_si128(r)));
            const std::uint32_t hi =
                std::uint32_t(_mm_cvtsi128_si32(_mm256_extracti128_si256(r, 1)));
            std::memcpy(out + x, &lo, 4);
            std::memcpy(out + x + 4, &hi, 4);
        }
        return x;
    }
#endif

    const cv::Mat& src_;
    cv::Mat& dst_;
    cv::Matx23d m_;
    int mode_;
    int first_col_, first_row_;  // the region's origin in the output frame
    const int *adelta_, *bdelta_;
    uchar cval_[4];
};

bool is_translation(const cv::Matx23d& m) {
    return m(0, 0) == 1.0 && m(0, 1) == 0.0 && m(1, 0) == 0.0 && m(1, 1) == 1.0;
}

}  // namespace

void translate_plane(const cv::Mat& src, cv::Mat& dst, double tx, double ty, int border_mode,
                     const cv::Scalar& border) {
    CV_Assert(src.depth() == CV_8U && src.channels() <= 4 && src.size() == dst.size() &&
              src.type() == dst.type() && src.data != dst.data);
    const TranslateBody body(src, dst, shift_of(tx, ty), border_mode, border);
    // Stripes of 32 rows; any split gives the same pixels.
    parallel_for(cv::Range(0, dst.rows), body, std::max(1, dst.rows / 32));
}

void warp_affine_c1(const cv::Mat& src, cv::Mat& dst, const cv::Matx23d& map, int border_mode,
                    const cv::Scalar& border) {
    warp_affine_c1(src, dst, map, {0, 0}, border_mode, border);
}

namespace {

// The per-column terms of an affine warp in 1/1024 px, as cv::warpAffine
// computes them (at the output frame's column, so that a region gets the
// whole frame's pixels): cols x terms then cols y terms, in a buffer of
// this thread reused between calls.
int* column_deltas(const cv::Matx23d& map, cv::Point origin, int cols) {
    thread_local std::vector<int> delta;
    delta.resize(2 * std::size_t(cols));
    int* adelta = delta.data();
    int* bdelta = adelta + cols;
    for (int x = 0; x < cols; ++x) {
        adelta[x] = cvRound(map(0, 0) * (x + origin.x) * 1024);
        bdelta[x] = cvRound(map(1, 0) * (x + origin.x) * 1024);
    }
    return adelta;
}

}  // namespace

void warp_affine_c1(const cv::Mat& src, cv::Mat& dst, const cv::Matx23d& map, cv::Point origin,
                    int border_mode, const cv::Scalar& border) {
    CV_Assert(src.type() == CV_8UC1 && dst.type() == CV_8UC1 && src.data != dst.data);
    int* adelta = column_deltas(map, origin, dst.cols);
    int* bdelta = adelta + dst.cols;
    const AffineC1Body body(src, dst, map, border_mode, border, adelta, bdelta, origin);
    parallel_for(cv::Range(0, dst.rows), body, std::max(1, dst.rows / 32));
}

namespace {

// One row of coverage_c1: 255 where the nearest source pixel is inside.
DISSTAB_AVX2_CLONES
void coverage_row(const int* __restrict adelta, const int* __restrict bdelta, int x0, int y0, int n,
                  int width, int height, uchar* __restrict out) {
    for (int x = 0; x < n; ++x) {
        const int sx = (x0 + adelta[x]) >> 10, sy = (y0 + bdelta[x]) >> 10;
        out[x] = unsigned(sx) < unsigned(width) && unsigned(sy) < unsigned(height) ? 255 : 0;
    }
}

}  // namespace

void coverage_c1(cv::Size src_size, cv::Mat& dst, const cv::Matx23d& map, cv::Point origin) {
    CV_Assert(dst.type() == CV_8UC1 && src_size.width < 32768 && src_size.height < 32768);
    // cv::warpAffine INTER_NEAREST: coordinates in 1/1024 px (per column
    // and per row, as for the bilinear warp), + 1/2 px, truncated; its
    // remap's constant border gives 0 outside. (Its clamp of the
    // coordinates to 16 bits keeps outside coordinates outside.)
    int* adelta = column_deltas(map, origin, dst.cols);
    int* bdelta = adelta + dst.cols;
    for (int y = 0; y < dst.rows; ++y) {
        const int yo = y + origin.y;
        const int x0 = cvRound((map(0, 1) * yo + map(0, 2)) * 1024) + 512;
        const int y0 = cvRound((map(1, 1) * yo + map(1, 2)) * 1024) + 512;
        coverage_row(adelta, bdelta, x0, y0, dst.cols, src_size.width, src_size.height,
                     dst.ptr<uchar>(y));
    }
}

bool covers_region(cv::Size src_size, const cv::Matx23d& map, const cv::Rect& region) {
    if (region.width <= 0 || region.height <= 0) return true;
    // The nearest source pixel of (x, y) is floor(u + 1/2) for
    // u = M00 x + M01 y + M02 (and likewise v), to within 1/1024 px: inside
    // for u in [0.01, W - 1.01]. u is affine, so over the region it is
    // extreme at the corners.
    const double margin = 0.01;
    const double xs[2] = {double(region.x), double(region.x + region.width - 1)};
    const double ys[2] = {double(region.y), double(region.y + region.height - 1)};
    for (double x : xs)
        for (double y : ys) {
            const double u = map(0, 0) * x + map(0, 1) * y + map(0, 2);
            const double v = map(1, 0) * x + map(1, 1) * y + map(1, 2);
            if (!(u >= margin && u <= src_size.width - 1 - margin && v >= margin &&
                  v <= src_size.height - 1 - margin))
                return false;
        }
    return true;
}

namespace {

DISSTAB_AVX2_CLONES
void column_sums(const uchar* __restrict row, std::uint16_t* __restrict acc, int n, bool first) {
    if (first)
        for (int x = 0; x < n; ++x) acc[x] = row[x];
    else
        for (int x = 0; x < n; ++x) acc[x] = std::uint16_t(acc[x] + row[x]);
}

template <int K>
void row_sums_fixed(const std::uint16_t* __restrict a, uchar* __restrict out, int n, float scale) {
    for (int x = 0; x < n; ++x, a += K) {
        int sum = 0;
        for (int j = 0; j < K; ++j) sum += a[j];
        out[x] = cv::saturate_cast<uchar>(float(sum) * scale);
    }
}

void row_sums(const std::uint16_t* a, uchar* out, int n, int k, float scale) {
    switch (k) {
        case 3:
            return row_sums_fixed<3>(a, out, n, scale);
        case 4:
            return row_sums_fixed<4>(a, out, n, scale);
        case 6:
            return row_sums_fixed<6>(a, out, n, scale);
        case 8:
            return row_sums_fixed<8>(a, out, n, scale);
        default:
            for (int x = 0; x < n; ++x, a += k) {
                int sum = 0;
                for (int j = 0; j < k; ++j) sum += a[j];
                out[x] = cv::saturate_cast<uchar>(float(sum) * scale);
            }
    }
}

}  // namespace

bool area_downscale(const cv::Mat& src, cv::Mat& dst, cv::Size size) {
    if (src.type() != CV_8UC1 || size.width <= 0 || size.height <= 0) return false;
    const int k = src.cols / size.width;
    if (k < 3 || k > 16 || src.cols != k * size.width || src.rows != k * size.height) return false;
    dst.create(size, CV_8UC1);
    // cv::resize INTER_AREA for an integer factor other than 2: the k x k
    // sum, times 1.f / k^2 in float, rounded to nearest even (cvRound).
    const float scale = 1.f / float(k * k);
    parallel_for(
        cv::Range(0, size.height),
        [&](const cv::Range& rows) {
            thread_local std::vector<std::uint16_t> acc;
            acc.resize(std::size_t(src.cols));
            for (int y = rows.start; y < rows.end; ++y) {
                for (int r = 0; r < k; ++r)
                    column_sums(src.ptr<uchar>(k * y + r), acc.data(), src.cols, r == 0);
                row_sums(acc.data(), dst.ptr<uchar>(y), size.width, k, scale);
            }
        },
        std::max(1, size.height / 16));
    return true;
}

void AffineCompensator::warp(const cv::Mat& src, cv::Mat& dst, const WarpRequest& warp,
                             cv::Size full_size, PlaneGeometry geometry,
                             const cv::Scalar& border) const {
    if (src.size() != dst.size() || src.type() != dst.type())
        throw std::invalid_argument("warp: source and destination differ in size or type");
    if (src.data == dst.data) throw std::invalid_argument("warp: cannot warp in place");
    if (!(warp.transform.zoom > 0)) throw std::invalid_argument("warp: the zoom must be positive");
    if (warp.transform.is_identity()) {
        src.copyTo(dst);
        return;
    }
    const cv::Matx23d map = plane_inverse_map(warp.transform, full_size, geometry);
    const int mode = warp.edge == EdgeMode::Replicate ? cv::BORDER_REPLICATE
                     : warp.edge == EdgeMode::Reflect ? cv::BORDER_REFLECT_101
                                                      : cv::BORDER_CONSTANT;
    if (src.depth() == CV_8U && src.channels() <= 4 && is_translation(map)) {
        translate_plane(src, dst, map(0, 2), map(1, 2), mode, border);
        return;
    }
    if (src.type() == CV_8UC1) {
        warp_affine_c1(src, dst, map, mode, border);
        return;
    }
    cv::warpAffine(src, dst, cv::Mat(map), dst.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   mode, border);
}

}  // namespace disstab
