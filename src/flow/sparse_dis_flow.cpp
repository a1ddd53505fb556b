#include "flow/sparse_dis_flow.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "util/cpu_dispatch.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace disstab {

namespace {

constexpr int kPatch = 8;    // DIS's patch size (OpenCV's default; the vector code assumes 8)
constexpr int kStride = 4;   // distance between patches: each pixel is in up to 2x2 of them
constexpr int kBorder = 16;  // replicated border of curr: a patch may start 7 px outside
constexpr float kEps = 0.001f;
constexpr float kInf = 1e10f;

}  // namespace

// cv::resize's coordinates along one axis, from a field of `src` samples to
// `dst`: computed in double, rounded to float, as cv::resize does.
// Horizontally, beyond an edge the weight goes to the edge column;
// vertically, the rows are clamped and both weights kept (i, i1).
void SparseDisFlow::ResizeAxis::build(int src_size, int dst_size, bool horizontal) {
    if (src == src_size && dst == dst_size && horizontal_ == horizontal) return;
    src = src_size;
    dst = dst_size;
    horizontal_ = horizontal;
    i.resize(std::size_t(dst));
    i1.resize(std::size_t(dst));
    f.resize(std::size_t(dst));
    const double scale = 1.0 / (double(dst) / double(src));
    for (int p = 0; p < dst; ++p) {
        float c = float((double(float(p)) + 0.5) * scale - 0.5);
        int c0 = int(std::floor(c));
        c -= float(c0);
        if (horizontal) {
            if (c0 < 0) c0 = 0, c = 0;
            if (c0 >= src - 1) c0 = src - 1, c = 0;
            i[std::size_t(p)] = c0;
            i1[std::size_t(p)] = c0;
        } else {
            i[std::size_t(p)] = std::min(std::max(c0, 0), src - 1);
            i1[std::size_t(p)] = std::min(std::max(c0 + 1, 0), src - 1);
        }
        f[std::size_t(p)] = c;
    }
}

// The patch arithmetic in eight-wide vectors (GCC vector extensions: AVX2 in
// the AVX2 clone, two SSE halves in the baseline one; element-wise IEEE
// operations and a fixed reduction order, so both give the same numbers).
namespace sparse_dis_detail {

// The helpers below take and return vectors; they are always inlined into
// the two clones, so the baseline's ABI for 32-byte vectors never applies.
// (GCC reports it at the end of the file, so the pragma stays on to there.)
#pragma GCC diagnostic ignored "-Wpsabi"

using v8 = float __attribute__((vector_size(32)));

__attribute__((always_inline)) inline v8 load8(const float* p) {
    v8 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
__attribute__((always_inline)) inline v8 splat(float x) {
    return v8{x, x, x, x, x, x, x, x};
}
__attribute__((always_inline)) inline float sum8(v8 v) {
    return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]));
}

/// A search level as the inverse search sees it.
struct LevelView {
    int w, h, ws, hs;
    const float *i0, *gx, *gy;  // stride w
    const float* i1;            // stride w + 2 * kBorder: curr with its border
    const float *txx, *tyy, *txy, *tx, *ty;
    float *ux, *uy;
    const float *cand_x, *cand_y;  // temporal candidates per patch, or null
};

using v4 = float __attribute__((vector_size(16)));

__attribute__((always_inline)) inline v4 low4(v8 v) {
    return __builtin_shufflevector(v, v, 0, 1, 2, 3);
}
__attribute__((always_inline)) inline v4 high4(v8 v) {
    return __builtin_shufflevector(v, v, 4, 5, 6, 7);
}
// OpenCV's four-lane sum: (a0 + a1) + (a2 + a3).
__attribute__((always_inline)) inline float sum4(v4 v) {
    return (v[0] + v[2]) + (v[1] + v[3]);
}

/// Mean-normalised SSD between prev's patch at (x0, y0) and curr's at
/// (x0 + u, y0 + v), bilinear; with the gradient sums of the Gauss-Newton
/// step when `grad`. OpenCV's arithmetic, operation for operation (its
/// four-tap weights, its four-lane sums of the left and right half of each
/// row), so that the flow is its flow to the bit: the estimator downstream
/// reacts visibly to differences of a thousandth of a pixel.
template <bool grad>
__attribute__((always_inline)) inline float patch_cost(const LevelView& l, int x0, int y0, float u,
                                                       float v, float& dux, float& duy) {
    const int s1 = l.w + 2 * kBorder;
    // Where the patch starts in curr (with its border): kept within one
    // patch of the frame, as OpenCV does.
    const float yi =
        std::min(std::max(float(y0) + v + float(kBorder), float(kBorder - kPatch) + 1.0f),
                 float(kBorder + l.h) - 1.0f);
    const float xi =
        std::min(std::max(float(x0) + u + float(kBorder), float(kBorder - kPatch) + 1.0f),
                 float(kBorder + l.w) - 1.0f);
    const float fy0 = std::floor(yi), fx0 = std::floor(xi);
    const float w11 = (yi - fy0) * (xi - fx0);
    const float w10 = (yi - fy0) * (fx0 + 1 - xi);
    const float w01 = (fy0 + 1 - yi) * (xi - fx0);
    const float w00 = (fy0 + 1 - yi) * (fx0 + 1 - xi);
    const float* p1 = l.i1 + int(yi) * s1 + int(xi);
    const float* p0 = l.i0 + y0 * l.w + x0;
    const v8 c00 = splat(w00), c01 = splat(w01), c10 = splat(w10), c11 = splat(w11);
    v8 a = load8(p1), b = load8(p1 + 1);
    const v4 z = {0, 0, 0, 0};
    v4 sd = z, sdd = z, sx = z, sy = z;
    for (int r = 0; r < kPatch; ++r) {
        p1 += s1;
        const v8 c = load8(p1), d = load8(p1 + 1);
        const v8 diff = c00 * a + c01 * b + c10 * c + c11 * d - load8(p0 + r * l.w);
        a = c;
        b = d;
        if (grad) {
            const v8 px = diff * load8(l.gx + (y0 + r) * l.w + x0);
            const v8 py = diff * load8(l.gy + (y0 + r) * l.w + x0);
            sx += low4(px) + high4(px);
            sy += low4(py) + high4(py);
        }
        const v8 dd = diff * diff;
        sdd += low4(dd) + high4(dd);
        sd += low4(diff) + high4(diff);
    }
    const float n = float(kPatch) * kPatch;
    const float sum_d = sum4(sd);
    if (grad) {
        const int k = (y0 / kStride) * l.ws + x0 / kStride;
        dux = sum4(sx) - sum_d * l.tx[k] / n;
        duy = sum4(sy) - sum_d * l.ty[k] / n;
    }
    return sum4(sdd) - sum_d * sum_d / n;
}

using v8i = int __attribute__((vector_size(32)));
using v8s = short __attribute__((vector_size(16)));

__attribute__((always_inline)) inline v8i load8s(const short* p) {
    v8s v;
    std::memcpy(&v, p, sizeof v);
    return __builtin_convertvector(v, v8i);
}

/// Gradient sums of every patch (the structure tensor of the Gauss-Newton
/// step, and the sums patch mean normalisation subtracts): sliding sums in
/// float in OpenCV's order (horizontal over each row, then vertical), so
/// that their rounding is its rounding. `aux` holds h x ws x 5 floats.
/// `gxt` and `gyt` are the gradients transposed (w rows of h): the
/// horizontal sums of eight rows run side by side in one vector, each lane
/// one row's sums with the scalar loop's operations (exact integer
/// products, then the same float additions in the same order).
DISSTAB_AVX2_CLONES
void patch_tensors(const short* gx, const short* gy, const short* gxt, const short* gyt, int w,
                   int h, int ws, float* aux, float* txx, float* tyy, float* txy, float* tx,
                   float* ty) {
    float* axx = aux;
    float* ayy = aux + h * ws;
    float* axy = aux + 2 * h * ws;
    float* ax = aux + 3 * h * ws;
    float* ay = aux + 4 * h * ws;
    int i = 0;
    for (; i + 8 <= h; i += 8) {
        const v8 z = splat(0.0f);
        v8 sxx = z, syy = z, sxy = z, sx = z, sy = z;
        auto store = [&](int js) {
            for (int r = 0; r < 8; ++r) {
                const int o = (i + r) * ws + js;
                axx[o] = sxx[r];
                ayy[o] = syy[r];
                axy[o] = sxy[r];
                ax[o] = sx[r];
                ay[o] = sy[r];
            }
        };
        for (int j = 0; j < kPatch; ++j) {
            const v8i x = load8s(gxt + j * h + i), y = load8s(gyt + j * h + i);
            sxx += __builtin_convertvector(x * x, v8);
            syy += __builtin_convertvector(y * y, v8);
            sxy += __builtin_convertvector(x * y, v8);
            sx += __builtin_convertvector(x, v8);
            sy += __builtin_convertvector(y, v8);
        }
        store(0);
        int js = 1;
        for (int j = kPatch; j < w; ++j) {
            const v8i x = load8s(gxt + j * h + i), y = load8s(gyt + j * h + i);
            const v8i xo = load8s(gxt + (j - kPatch) * h + i),
                      yo = load8s(gyt + (j - kPatch) * h + i);
            sxx += __builtin_convertvector(x * x - xo * xo, v8);
            syy += __builtin_convertvector(y * y - yo * yo, v8);
            sxy += __builtin_convertvector(x * y - xo * yo, v8);
            sx += __builtin_convertvector(x - xo, v8);
            sy += __builtin_convertvector(y - yo, v8);
            if ((j - kPatch + 1) % kStride == 0 && js < ws) store(js++);
        }
    }
    for (; i < h; ++i) {
        float sxx = 0, syy = 0, sxy = 0, sx = 0, sy = 0;
        const short* xr = gx + i * w;
        const short* yr = gy + i * w;
        for (int j = 0; j < kPatch; ++j) {
            sxx += xr[j] * xr[j];
            syy += yr[j] * yr[j];
            sxy += xr[j] * yr[j];
            sx += xr[j];
            sy += yr[j];
        }
        axx[i * ws] = sxx;
        ayy[i * ws] = syy;
        axy[i * ws] = sxy;
        ax[i * ws] = sx;
        ay[i * ws] = sy;
        int js = 1;
        for (int j = kPatch; j < w; ++j) {
            sxx += (xr[j] * xr[j] - xr[j - kPatch] * xr[j - kPatch]);
            syy += (yr[j] * yr[j] - yr[j - kPatch] * yr[j - kPatch]);
            sxy += (xr[j] * yr[j] - xr[j - kPatch] * yr[j - kPatch]);
            sx += (xr[j] - xr[j - kPatch]);
            sy += (yr[j] - yr[j - kPatch]);
            if ((j - kPatch + 1) % kStride == 0 && js < ws) {
                axx[i * ws + js] = sxx;
                ayy[i * ws + js] = syy;
                axy[i * ws + js] = sxy;
                ax[i * ws + js] = sx;
                ay[i * ws + js] = sy;
                ++js;
            }
        }
    }
    std::vector<float> c(5 * ws, 0.0f);
    float *cxx = c.data(), *cyy = cxx + ws, *cxy = cyy + ws, *cx = cxy + ws, *cy = cx + ws;
    for (int i = 0; i < kPatch; ++i)
        for (int j = 0; j < ws; ++j) {
            cxx[j] += axx[i * ws + j];
            cyy[j] += ayy[i * ws + j];
            cxy[j] += axy[i * ws + j];
            cx[j] += ax[i * ws + j];
            cy[j] += ay[i * ws + j];
        }
    auto store = [&](int is) {
        for (int j = 0; j < ws; ++j) {
            txx[is * ws + j] = cxx[j];
            tyy[is * ws + j] = cyy[j];
            txy[is * ws + j] = cxy[j];
            tx[is * ws + j] = cx[j];
            ty[is * ws + j] = cy[j];
        }
    };
    store(0);
    const int hs = 1 + (h - kPatch) / kStride;
    int is = 1;
    for (int i = kPatch; i < h; ++i) {
        for (int j = 0; j < ws; ++j) {
            cxx[j] += (axx[i * ws + j] - axx[(i - kPatch) * ws + j]);
            cyy[j] += (ayy[i * ws + j] - ayy[(i - kPatch) * ws + j]);
            cxy[j] += (axy[i * ws + j] - axy[(i - kPatch) * ws + j]);
            cx[j] += (ax[i * ws + j] - ax[(i - kPatch) * ws + j]);
            cy[j] += (ay[i * ws + j] - ay[(i - kPatch) * ws + j]);
        }
        if ((i - kPatch + 1) % kStride == 0 && is < hs) store(is++);
    }
}

/// One level's inverse search (Kroeger et al. 2016, section 2.1; OpenCV's
/// sweep order): each patch starts from the coarser level's flow already in
/// ux/uy, takes the best of it, the temporal candidate and the neighbours
/// already visited in this sweep, then descends on the patch SSD; the sweeps
/// alternate direction, and propagation stays inside a stripe of patch rows.
DISSTAB_AVX2_CLONES
void inverse_search(const LevelView& l, int iterations, int passes, int stripes, float step_scale) {
    const int inner = iterations / std::max(1, passes);
    const int stripe_rows = (l.hs + stripes - 1) / stripes;
    float dux = 0, duy = 0;
    for (int pass = 0; pass < passes; ++pass) {
        const int dir = pass % 2 == 0 ? 1 : -1;
        for (int s = 0; s < stripes; ++s) {
            const int lo = std::min(s * stripe_rows, l.hs),
                      hi = std::min((s + 1) * stripe_rows, l.hs);
            if (lo >= hi) continue;
            const int is0 = dir > 0 ? lo : hi - 1, is1 = dir > 0 ? hi : lo - 1;
            const int js0 = dir > 0 ? 0 : l.ws - 1, js1 = dir > 0 ? l.ws : -1;
            for (int is = is0; is != is1; is += dir)
                for (int js = js0; js != js1; js += dir) {
                    const int k = is * l.ws + js;
                    const int x0 = js * kStride, y0 = is * kStride;
                    float& u = l.ux[k];
                    float& v = l.uy[k];
                    float best = patch_cost<false>(l, x0, y0, u, v, dux, duy);
                    if (l.cand_x) {
                        const float c =
                            patch_cost<false>(l, x0, y0, l.cand_x[k], l.cand_y[k], dux, duy);
                        if (c < best) {
                            best = c;
                            u = l.cand_x[k];
                            v = l.cand_y[k];
                        }
                    }
                    if (js != js0) {
                        const int n = k - dir;
                        const float c = patch_cost<false>(l, x0, y0, l.ux[n], l.uy[n], dux, duy);
                        if (c < best) {
                            best = c;
                            u = l.ux[n];
                            v = l.uy[n];
                        }
                    }
                    if (is != is0) {
                        const int n = k - dir * l.ws;
                        const float c = patch_cost<false>(l, x0, y0, l.ux[n], l.uy[n], dux, duy);
                        if (c < best) {
                            best = c;
                            u = l.ux[n];
                            v = l.uy[n];
                        }
                    }
                    float det = l.txx[k] * l.tyy[k] - l.txy[k] * l.txy[k];
                    if (std::fabs(det) < kEps) det = kEps;
                    const float h11 = step_scale * l.tyy[k] / det,
                                h12 = -step_scale * l.txy[k] / det,
                                h22 = step_scale * l.txx[k] / det;
                    float cu = u, cv = v, last = kInf;
                    for (int t = 0; t < inner; ++t) {
                        const float ssd = patch_cost<true>(l, x0, y0, cu, cv, dux, duy);
                        cu -= h11 * dux + h12 * duy;
                        cv -= h12 * dux + h22 * duy;
                        // Stop when the patch distance stops falling (OpenCV's
                        // rule: the step just taken is kept).
                        if (ssd >= last) break;
                        last = ssd;
                    }
                    // A descent that ran off further than a patch from where
                    // it started found something else: keep the start.
                    if (cv::norm(cv::Vec2f(cu - u, cv - v)) <= kPatch) {
                        u = cu;
                        v = cv;
                    }
                }
        }
    }
}

}  // namespace sparse_dis_detail

using sparse_dis_detail::LevelView;

SparseDisFlow::SparseDisFlow(const SparseDisOptions& options) : options_(options) {}

void SparseDisFlow::reset() {
    last_curr_.release();
    cand_x_.clear();
    cand_y_.clear();
    cand_frame_ = {};
}

// The pyramid of OpenCV's DIS: the finest level by an area average of the
// frame, each coarser one half the one below. The previous pair's curr is
// usually this pair's prev (a stream): its pyramid is kept, and reused when
// the bytes are the same.
void SparseDisFlow::build_pyramids(const cv::Mat& prev, const cv::Mat& curr, int levels) {
    const bool reuse = !last_curr_.empty() && last_curr_.size() == prev.size() &&
                       int(curr_pyr_.size()) == levels + 1 && prev.isContinuous() &&
                       last_curr_.isContinuous() &&
                       std::memcmp(last_curr_.data, prev.data, prev.total()) == 0;
    if (reuse) std::swap(prev_pyr_, curr_pyr_);
    prev_pyr_.resize(levels + 1);
    curr_pyr_.resize(levels + 1);
    const int fraction = 1 << finest_;
    for (int which = reuse ? 1 : 0; which < 2; ++which) {
        const cv::Mat& frame = which == 0 ? prev : curr;
        std::vector<cv::Mat>& pyr = which == 0 ? prev_pyr_ : curr_pyr_;
        if (finest_ == 0)
            frame.copyTo(pyr[0]);
        else
            cv::resize(frame, pyr[finest_], cv::Size(frame.cols / fraction, frame.rows / fraction),
                       0, 0, cv::INTER_AREA);
        for (int l = finest_ + 1; l <= levels; ++l)
            cv::resize(pyr[l - 1], pyr[l], cv::Size(pyr[l - 1].cols / 2, pyr[l - 1].rows / 2), 0, 0,
                       cv::INTER_AREA);
    }
    curr.copyTo(last_curr_);
}

void SparseDisFlow::prepare_level(int level) {
    Level& l = levels_[level];
    const cv::Mat& i0 = prev_pyr_[level];
    l.w = i0.cols;
    l.h = i0.rows;
    l.ws = 1 + (l.w - kPatch) / kStride;
    l.hs = 1 + (l.h - kPatch) / kStride;
    i0.convertTo(l.i0f, CV_32F);
    cv::spatialGradient(i0, l.gx16, l.gy16);  // 3x3 Sobel, as OpenCV's DIS (unnormalised)
    l.gx16.convertTo(l.gx, CV_32F);
    l.gy16.convertTo(l.gy, CV_32F);
    cv::Mat ext;
    cv::copyMakeBorder(curr_pyr_[level], ext, kBorder, kBorder, kBorder, kBorder,
                       cv::BORDER_REPLICATE);
    ext.convertTo(l.i1f, CV_32F);
    const std::size_t n = std::size_t(l.ws) * l.hs;
    for (auto* v : {&l.txx, &l.tyy, &l.txy, &l.tx, &l.ty, &l.ux, &l.uy}) v->resize(n);
    l.aux.resize(std::size_t(5) * l.h * l.ws);
    cv::transpose(l.gx16, l.gx16t);
    cv::transpose(l.gy16, l.gy16t);
    sparse_dis_detail::patch_tensors(l.gx16.ptr<short>(), l.gy16.ptr<short>(), l.gx16t.ptr<short>(),
                                     l.gy16t.ptr<short>(), l.w, l.h, l.ws, l.aux.data(),
                                     l.txx.data(), l.tyy.data(), l.txy.data(), l.tx.data(),
                                     l.ty.data());
}

#if defined(__SSE2__)
namespace {
// (a[0], a[1], b[0], b[1])
inline __m128 pair_of_pairs(const float* a, const float* b) {
    return _mm_loadh_pi(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(a)),
                        reinterpret_cast<const __m64*>(b));
}
}  // namespace
#endif

// The dense flow of a level at one pixel, DIS's densification (eq. 3 of the
// paper): the flows of the patches that cover it, each weighted by how well
// it explains this pixel, 1 / max(1, |curr(p + u) - prev(p)|).
cv::Point2f SparseDisFlow::dense_at(const Level& l, int x, int y) const {
    auto range = [](int p, int size_patches) {
        const int hi = std::min(size_patches - 1, p / kStride);
        int lo = p >= kPatch ? (p - kPatch) / kStride + 1 : 0;
        return cv::Point(std::min(lo, hi), hi);
    };
    const cv::Point ri = range(y, l.hs), rj = range(x, l.ws);
    const int s1 = l.w + 2 * kBorder;
    const float* i1 = l.i1f.ptr<float>(kBorder) + kBorder;
    const float i0 = l.i0f.ptr<float>(y)[x];
    float su = 0, sv = 0, sw = 0;
#if defined(__SSE2__)
    // Away from the level's edges a pixel is in 2 x 2 patches: their four
    // weights side by side in one SSE2 vector, each lane the scalar loop's
    // float operations in its order (max(0, a) and min(hi, a) as minps /
    // maxps with the operands in std::max's and std::min's order, so even a
    // NaN goes the same way), and the three sums added in the loop's order.
    if (ri.y == ri.x + 1 && rj.y == rj.x + 1) {
        const int k0 = ri.x * l.ws + rj.x, k1 = k0 + l.ws;
        const __m128 ux = pair_of_pairs(&l.ux[std::size_t(k0)], &l.ux[std::size_t(k1)]);
        const __m128 uy = pair_of_pairs(&l.uy[std::size_t(k0)], &l.uy[std::size_t(k1)]);
        const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
        const __m128 xm = _mm_min_ps(_mm_set1_ps(l.w - 1.0f - kEps),
                                     _mm_max_ps(zero, _mm_add_ps(_mm_set1_ps(float(x)), ux)));
        const __m128 ym = _mm_min_ps(_mm_set1_ps(l.h - 1.0f - kEps),
                                     _mm_max_ps(zero, _mm_add_ps(_mm_set1_ps(float(y)), uy)));
        const __m128i xl = _mm_cvttps_epi32(xm), yl = _mm_cvttps_epi32(ym);
        const __m128 fxl = _mm_cvtepi32_ps(xl), fyl = _mm_cvtepi32_ps(yl);
        const __m128 ax = _mm_sub_ps(xm, fxl), ay = _mm_sub_ps(ym, fyl);
        const __m128 bx = _mm_sub_ps(_mm_add_ps(fxl, one), xm);
        const __m128 by = _mm_sub_ps(_mm_add_ps(fyl, one), ym);
        alignas(16) int xs[4], ys[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(xs), xl);
        _mm_store_si128(reinterpret_cast<__m128i*>(ys), yl);
        // Each lane's four taps: r0[0], r0[1] and r1[0], r1[1] as two pairs.
        __m128 top[2], bottom[2];
        for (int h = 0; h < 2; ++h) {
            const float* a = i1 + ys[2 * h] * s1 + xs[2 * h];
            const float* b = i1 + ys[2 * h + 1] * s1 + xs[2 * h + 1];
            top[h] = pair_of_pairs(a, b);
            bottom[h] = pair_of_pairs(a + s1, b + s1);
        }
        const __m128 r00 = _mm_shuffle_ps(top[0], top[1], _MM_SHUFFLE(2, 0, 2, 0));
        const __m128 r01 = _mm_shuffle_ps(top[0], top[1], _MM_SHUFFLE(3, 1, 3, 1));
        const __m128 r10 = _mm_shuffle_ps(bottom[0], bottom[1], _MM_SHUFFLE(2, 0, 2, 0));
        const __m128 r11 = _mm_shuffle_ps(bottom[0], bottom[1], _MM_SHUFFLE(3, 1, 3, 1));
        __m128 diff = _mm_mul_ps(_mm_mul_ps(ax, ay), r11);
        diff = _mm_add_ps(diff, _mm_mul_ps(_mm_mul_ps(bx, ay), r10));
        diff = _mm_add_ps(diff, _mm_mul_ps(_mm_mul_ps(ax, by), r01));
        diff = _mm_add_ps(diff, _mm_mul_ps(_mm_mul_ps(bx, by), r00));
        diff = _mm_sub_ps(diff, _mm_set1_ps(i0));
        const __m128 mag = _mm_andnot_ps(_mm_set1_ps(-0.0f), diff);
        const __m128 wgt = _mm_div_ps(one, _mm_max_ps(mag, one));
        alignas(16) float w[4], wu[4], wv[4];
        _mm_store_ps(w, wgt);
        _mm_store_ps(wu, _mm_mul_ps(wgt, ux));
        _mm_store_ps(wv, _mm_mul_ps(wgt, uy));
        for (int i = 0; i < 4; ++i) {
            su += wu[i];
            sv += wv[i];
            sw += w[i];
        }
        return {su / sw, sv / sw};
    }
#endif
    for (int is = ri.x; is <= ri.y; ++is)
        for (int js = rj.x; js <= rj.y; ++js) {
            const int k = is * l.ws + js;
            const float xm = std::min(std::max(x + l.ux[k], 0.0f), l.w - 1.0f - kEps);
            const float ym = std::min(std::max(y + l.uy[k], 0.0f), l.h - 1.0f - kEps);
            const int xl = int(xm), yl = int(ym), xu = xl + 1, yu = yl + 1;
            const float* r0 = i1 + yl * s1 + xl;
            const float* r1 = r0 + s1;
            // OpenCV's four terms, in its order.
            const float diff = (xm - xl) * (ym - yl) * r1[1] + (xu - xm) * (ym - yl) * r1[0] +
                               (xm - xl) * (yu - ym) * r0[1] + (xu - xm) * (yu - ym) * r0[0] - i0;
            const float wgt = 1 / std::max(1.0f, std::fabs(diff));
            su += wgt * l.ux[k];
            sv += wgt * l.uy[k];
            sw += wgt;
        }
    return {su / sw, sv / sw};
}

namespace {

// cv::resize's bilinear interpolation (pixel centres aligned, the edges
// clamped) of a src_w x src_h field to dst_w x dst_h, read at (x, y) of the
// destination: only the (up to) four source values it needs are asked for.
// For a 2x reduction cv::resize averages 2x2 blocks, which is the same. The
// coordinates of each destination column and row come from `ax` and `ay`
// (ResizeAxis: computed once per size, not once per read).
template <class Field, class Axis>
cv::Point2f resized_at(Field&& field, const Axis& ax, const Axis& ay, int x, int y) {
    const int xi = ax.i[std::size_t(x)];
    const float fx = ax.f[std::size_t(x)];
    const int y0 = ay.i[std::size_t(y)], y1 = ay.i1[std::size_t(y)];
    const float fy = ay.f[std::size_t(y)];
    auto row = [&](int r) {
        const cv::Point2f a = field(xi, r);
        if (fx == 0) return a;
        return (1.f - fx) * a + fx * field(xi + 1, r);
    };
    const cv::Point2f top = row(y0);
    if (fy == 0) return top;
    const cv::Point2f bottom = y1 == y0 ? top : row(y1);
    return (1.f - fy) * top + fy * bottom;
}

}  // namespace

// The coarse level's dense flow resized to a w x h grid, read at (x, y).
cv::Point2f SparseDisFlow::upsampled(const Level& coarse, const Level& fine, int x, int y) const {
    return resized_at([&](int u, int v) { return dense_at(coarse, u, v); }, fine.up_x, fine.up_y, x,
                      y);
}

cv::Point2f SparseDisFlow::finest_dense(int x, int y) {
    const Level& f = levels_[finest_];
    const std::size_t k = std::size_t(y) * f.w + x;
    if (stamps_[k] != stamp_) {
        memo_[k] = dense_at(f, x, y);
        stamps_[k] = stamp_;
    }
    return memo_[k];
}

// OpenCV's last steps: the finest level's dense flow resized to the frame
// and scaled to its pixels.
cv::Point2f SparseDisFlow::frame_flow(int x, int y) {
    return float(1 << finest_) *
           resized_at([&](int u, int v) { return finest_dense(u, v); }, frame_x_, frame_y_, x, y);
}

// What cv::DISOpticalFlow does with the flow it is handed (the previous
// pair's, which the estimator passes back): resized to each level, divided
// by the level's scale, and read at each patch's corner plus half a patch
// as a candidate. This pair's flow is known only where it is asked for, so
// the candidates of the next pair are computed now, at those places only.
void SparseDisFlow::make_temporal_candidates() {
    cand_x_.assign(coarsest_ + 1, {});
    cand_y_.assign(coarsest_ + 1, {});
    for (int level = finest_; level <= coarsest_; ++level) {
        Level& l = levels_[level];
        l.cand_x.build(frame_.width, l.w, true);
        l.cand_y.build(frame_.height, l.h, false);
        const float scale = 1.0f / float(1 << level);
        std::vector<float>& cx = cand_x_[level];
        std::vector<float>& cy = cand_y_[level];
        cx.resize(std::size_t(l.ws) * l.hs);
        cy.resize(cx.size());
        for (int is = 0; is < l.hs; ++is)
            for (int js = 0; js < l.ws; ++js) {
                const cv::Point2f v =
                    scale * resized_at([&](int u, int w) { return frame_flow(u, w); }, l.cand_x,
                                       l.cand_y, js * kStride + kPatch / 2,
                                       is * kStride + kPatch / 2);
                cx[is * l.ws + js] = v.x;
                cy[is * l.ws + js] = v.y;
            }
    }
    cand_frame_ = frame_;
}

void SparseDisFlow::calc(const cv::Mat& prev, const cv::Mat& curr,
                         const std::vector<cv::Point>& points, std::vector<cv::Point2f>& flows) {
    CV_Assert(prev.type() == CV_8UC1 && curr.type() == CV_8UC1 && prev.size() == curr.size());
    const float nan = std::numeric_limits<float>::quiet_NaN();
    flows.assign(points.size(), cv::Point2f(nan, nan));
    finest_ = std::max(0, options_.finest_level);
    const int fraction = 1 << finest_;
    if (prev.cols / fraction < kPatch || prev.rows / fraction < kPatch) return;
    // OpenCV's number of levels: a quarter of the frame's width at the
    // coarsest, which keeps a patch's size.
    coarsest_ = std::min(
        int(std::log(std::max(prev.cols, prev.rows) / (4.0 * kPatch)) / std::log(2.0) + 0.5),
        int(std::log(std::min(prev.cols, prev.rows) / double(kPatch)) / std::log(2.0)));
    coarsest_ = std::max(coarsest_, finest_);
    const cv::Mat p = prev.isContinuous() ? prev : prev.clone();
    const cv::Mat c = curr.isContinuous() ? curr : curr.clone();
    build_pyramids(p, c, coarsest_);
    levels_.resize(coarsest_ + 1);
    frame_ = prev.size();

    const bool temporal = options_.temporal_candidates && cand_frame_ == frame_ &&
                          int(cand_x_.size()) == coarsest_ + 1;
    for (int level = coarsest_; level >= finest_; --level) {
        prepare_level(level);
        Level& l = levels_[level];
        if (level == coarsest_) {
            std::fill(l.ux.begin(), l.ux.end(), 0.0f);
            std::fill(l.uy.begin(), l.uy.end(), 0.0f);
        } else {
            // Each patch starts from the coarser level's flow at its centre
            // (OpenCV reads the upsampled flow at the patch's corner plus
            // half a patch), doubled to this level's pixels.
            const Level& coarse = levels_[level + 1];
            l.up_x.build(coarse.w, l.w, true);
            l.up_y.build(coarse.h, l.h, false);
            for (int is = 0; is < l.hs; ++is)
                for (int js = 0; js < l.ws; ++js) {
                    const cv::Point2f f =
                        upsampled(coarse, l, js * kStride + kPatch / 2, is * kStride + kPatch / 2);
                    l.ux[is * l.ws + js] = 2 * f.x;
                    l.uy[is * l.ws + js] = 2 * f.y;
                }
        }
        const LevelView view{l.w,
                             l.h,
                             l.ws,
                             l.hs,
                             l.i0f.ptr<float>(),
                             l.gx.ptr<float>(),
                             l.gy.ptr<float>(),
                             l.i1f.ptr<float>(),
                             l.txx.data(),
                             l.tyy.data(),
                             l.txy.data(),
                             l.tx.data(),
                             l.ty.data(),
                             l.ux.data(),
                             l.uy.data(),
                             temporal ? cand_x_[level].data() : nullptr,
                             temporal ? cand_y_[level].data() : nullptr};
        sparse_dis_detail::inverse_search(view, options_.iterations, options_.passes,
                                          std::max(1, options_.stripes), options_.step_scale);
    }

    const Level& f = levels_[finest_];
    frame_x_.build(f.w, frame_.width, true);
    frame_y_.build(f.h, frame_.height, false);
    memo_.resize(std::size_t(f.w) * f.h);
    stamps_.resize(memo_.size(), 0);
    if (++stamp_ == 0) {  // wrapped: forget every stamp
        std::fill(stamps_.begin(), stamps_.end(), 0);
        stamp_ = 1;
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
        const cv::Point q = points[i];
        if (q.x < 0 || q.y < 0 || q.x >= prev.cols || q.y >= prev.rows) continue;
        flows[i] = frame_flow(q.x, q.y);
    }
    if (options_.temporal_candidates) make_temporal_candidates();
}

}  // namespace disstab
