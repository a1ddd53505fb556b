#include "estimators/patch_match.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "util/cpu_dispatch.hpp"

namespace disstab {

namespace {

// Vertex of the parabola through (-1, a), (0, b), (1, c), the samples of a
// matching cost around its integer minimum: the sub-pixel offset, in
// [-0.5, 0.5] (further would mean the integer minimum was not the minimum).
double parabola_vertex(double a, double b, double c) {
    const double curvature = a - 2 * b + c;
    if (!(curvature > 0)) return 0.0;
    return std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
}

// One search: the clipped window and the template copied into buffers
// whose rows are padded to whole vectors of kLanes pixels (CV_8U templates
// widened to 16 bits), so that every load stays inside the buffers and the
// padding lanes are masked out of the sums.
template <typename Pixel, typename TemplatePixel>
struct PaddedSearch {
    static constexpr int kLanes = 8;
    int rows = 0, cols = 0;  // template
    int nv = 0;              // vectors per template row
    int stride = 0;          // of the window buffer, in pixels
    const Pixel* window = nullptr;
    const TemplatePixel* templ = nullptr;

    PaddedSearch(const cv::Mat& win, const cv::Mat& t) {
        thread_local std::vector<Pixel> wbuf;
        thread_local std::vector<TemplatePixel> tbuf;
        rows = t.rows;
        cols = t.cols;
        nv = (cols + kLanes - 1) / kLanes;
        stride = win.cols + kLanes;
        wbuf.resize(std::size_t(stride) * win.rows);
        for (int y = 0; y < win.rows; ++y)
            std::copy_n(win.ptr<Pixel>(y), win.cols, wbuf.data() + std::size_t(y) * stride);
        tbuf.assign(std::size_t(nv) * kLanes * rows, TemplatePixel(0));
        for (int y = 0; y < rows; ++y)
            std::copy_n(t.ptr<Pixel>(y), cols, tbuf.data() + std::size_t(y) * nv * kLanes);
        window = wbuf.data();
        templ = tbuf.data();
    }

    /// Lane l of a row's last vector holds a template pixel, not padding.
    bool in_template(int l) const { return (nv - 1) * kLanes + l < cols; }
};

template <typename Pixel>
struct Search;

template <>
struct Search<uchar> : PaddedSearch<uchar, std::int16_t> {
    using Cost = std::int64_t;
    std::int16_t last_mask[kLanes] = {};

    Search(const cv::Mat& win, const cv::Mat& t) : PaddedSearch(win, t) {
        for (int l = 0; l < kLanes; ++l)
            last_mask[l] = in_template(l) ? std::int16_t(-1) : std::int16_t(0);
    }

    // SSD of the template at cost-map position (x, y), exact; the sum stops
    // once it exceeds `bound` (the value returned is then only > bound).
    Cost cost(int x, int y, Cost bound) const {
        Cost total = 0;
        for (int r = 0; r < rows; ++r) {
            const uchar* a = window + std::size_t(y + r) * stride + x;
            const std::int16_t* t = templ + std::size_t(r) * nv * kLanes;
#if defined(__SSE2__)
            const __m128i zero = _mm_setzero_si128();
            __m128i acc = zero;
            for (int v = 0; v < nv; ++v) {
                const __m128i pa = _mm_unpacklo_epi8(
                    _mm_loadl_epi64(reinterpret_cast<const __m128i*>(a + v * kLanes)), zero);
                __m128i d = _mm_sub_epi16(
                    pa, _mm_loadu_si128(reinterpret_cast<const __m128i*>(t + v * kLanes)));
                if (v == nv - 1)
                    d = _mm_and_si128(d,
                                      _mm_loadu_si128(reinterpret_cast<const __m128i*>(last_mask)));
                acc = _mm_add_epi32(acc, _mm_madd_epi16(d, d));
            }
            acc = _mm_add_epi32(acc, _mm_shuffle_epi32(acc, _MM_SHUFFLE(1, 0, 3, 2)));
            acc = _mm_add_epi32(acc, _mm_shuffle_epi32(acc, _MM_SHUFFLE(2, 3, 0, 1)));
            total += _mm_cvtsi128_si32(acc);
#else
            int row = 0;
            for (int i = 0; i < cols; ++i) {
                const int d = int(a[i]) - int(t[i]);
                row += d * d;
            }
            total += row;
#endif
            if (total > bound) return total;
        }
        return total;
    }
};

// Float costs: 8 lanes (lane l sums elements l, l + 8, ... of a template
// row), each row's lanes added as
// ((s0 + s4) + (s2 + s6)) + ((s1 + s5) + (s3 + s7)). GCC's vector extension
// gives the same lane arithmetic in every clone (AVX2: one register, the
// default: two SSE halves; no FMA, no reassociation), so the cost, and the
// minimum, do not depend on the CPU.
using v8f = float __attribute__((vector_size(32)));
using v8i = std::int32_t __attribute__((vector_size(32)));

template <>
struct Search<float> : PaddedSearch<float, float> {
    using Cost = float;
    v8i last_mask = {};

    Search(const cv::Mat& win, const cv::Mat& t) : PaddedSearch(win, t) {
        for (int l = 0; l < kLanes; ++l) last_mask[l] = in_template(l) ? -1 : 0;
    }

    Cost cost(int x, int y, Cost bound) const;
};

inline float f32_cost(const Search<float>& s, int x, int y, float bound) {
    float total = 0;
    for (int r = 0; r < s.rows; ++r) {
        v8f acc = {};
        const float* a = s.window + std::size_t(y + r) * s.stride + x;
        const float* t = s.templ + std::size_t(r) * s.nv * 8;
        for (int v = 0; v < s.nv; ++v) {
            v8f va, vt;
            std::memcpy(&va, a + 8 * v, sizeof va);
            std::memcpy(&vt, t + 8 * v, sizeof vt);
            v8f d = va - vt;
            if (v == s.nv - 1) d = (v8f)((v8i)d & s.last_mask);
            acc += d * d;
        }
        total += ((acc[0] + acc[4]) + (acc[2] + acc[6])) + ((acc[1] + acc[5]) + (acc[3] + acc[7]));
        if (total > bound) return total;
    }
    return total;
}

DISSTAB_AVX2_CLONES
float f32_cost_clone(const Search<float>& s, int x, int y, float bound) {
    return f32_cost(s, x, y, bound);
}

Search<float>::Cost Search<float>::cost(int x, int y, Cost bound) const {
    return f32_cost_clone(*this, x, y, bound);
}

// best_only's scan over a float cost map, in one clone: every position but
// the guess (already costed: *best at *bx, *by), each sum stopped above the
// best so far; ties to the first in raster order.
DISSTAB_AVX2_CLONES
void f32_scan(const Search<float>& s, int cols, int rows, float* best, int* bx, int* by) {
    const int gx = *bx, gy = *by;
    // A pre-filter for eight neighbouring positions at once: their sums
    // over the positions rather than over a row (one load per template
    // pixel serves all eight), row after row until every one of them is
    // above the best. It adds the same squares in another order, so it is
    // only trusted with a margin far above float rounding (1e-4 relative,
    // against ~1e-5 for 225 terms): above it, the position's own sum is
    // above the best too, and would stop. It skips only positions the
    // search would skip; the others get their own sum.
    constexpr float kMargin = 1.0f + 1e-4f;
    // Before that, a lower bound of eight positions' sums from row sums
    // alone (successive elimination, Li and Salari, IEEE TIP 1995): by
    // Cauchy-Schwarz, (sum of a row's n differences)^2 <= n * (sum of their
    // squares), so sum over rows of (window row sum - template row sum)^2 / n
    // never exceeds the SSD. The window's row sums at every position cost
    // one pass; the bound then costs one subtraction per template row, where
    // the pre-filter costs a template row's n. Its float rounding (sums of
    // <= 16 normalised values) is far inside the 1e-3 relative + 1e-2
    // absolute margin it is trusted with, so it too skips only positions
    // the search would skip.
    thread_local std::vector<float> row_sums;
    const int sum_rows = rows + s.rows - 1;
    const int sum_cols = (cols + 7) / 8 * 8;
    row_sums.resize(std::size_t(sum_rows) * sum_cols);
    for (int y = 0; y < sum_rows; ++y) {
        const float* a = s.window + std::size_t(y) * s.stride;
        float* out = row_sums.data() + std::size_t(y) * sum_cols;
        for (int x0 = 0; x0 < sum_cols; x0 += 8) {
            v8f acc = {};
            for (int c = 0; c < s.cols; ++c) {
                v8f va;
                std::memcpy(&va, a + x0 + c, sizeof va);
                acc += va;
            }
            std::memcpy(out + x0, &acc, sizeof acc);
        }
    }
    float templ_sums[64];
    const bool bounded = s.rows <= 64;
    for (int r = 0; bounded && r < s.rows; ++r) {
        const float* t = s.templ + std::size_t(r) * s.nv * 8;
        float sum = 0;
        for (int c = 0; c < s.cols; ++c) sum += t[c];
        templ_sums[r] = sum;
    }
    const float inv_n = 1.0f / float(s.cols);
    for (int y = 0; y < rows; ++y)
        for (int x0 = 0; x0 < cols; x0 += 8) {
            const int valid = std::min(8, cols - x0);
            const float limit = *best * kMargin;
            v8f bound = {};
            if (bounded) {
                for (int r = 0; r < s.rows; ++r) {
                    v8f h;
                    std::memcpy(&h, row_sums.data() + std::size_t(y + r) * sum_cols + x0, sizeof h);
                    const v8f d = h - templ_sums[r];
                    bound += d * d;
                }
                bound *= inv_n;
                const float bound_limit = *best * (1.0f + 1e-3f) + 1e-2f;
                int k = 0;
                while (k < valid && bound[k] > bound_limit) ++k;
                if (k == valid) continue;  // all eight above the best
            }
            v8f pre = {};
            for (int r = 0; r < s.rows; ++r) {
                const float* a = s.window + std::size_t(y + r) * s.stride + x0;
                const float* t = s.templ + std::size_t(r) * s.nv * 8;
                for (int c = 0; c < s.cols; ++c) {
                    v8f va;
                    std::memcpy(&va, a + c, sizeof va);
                    const v8f d = va - t[c];
                    pre += d * d;
                }
                int k = 0;
                while (k < valid && pre[k] > limit) ++k;
                if (k == valid) break;
            }
            const int x_end = std::min(cols, x0 + 8);
            for (int x = x0; x < x_end; ++x) {
                if (x == gx && y == gy) continue;
                if (pre[x - x0] > *best * kMargin) continue;
                if (bounded && bound[x - x0] > *best * (1.0f + 1e-3f) + 1e-2f) continue;
                const float c = f32_cost(s, x, y, *best);
                if (c > *best) continue;
                if (c < *best || y < *by || (y == *by && x < *bx)) {
                    *best = c;
                    *bx = x;
                    *by = y;
                }
            }
        }
}

struct Window {
    cv::Rect region;  // of the image, clipped
    int half = 0;
    bool ok = false;
};

Window clip_window(const cv::Mat& image, const cv::Mat& templ, cv::Point centre, int radius_px) {
    CV_Assert(image.type() == templ.type() &&
              (image.type() == CV_8UC1 || image.type() == CV_32FC1));
    Window w;
    w.half = templ.cols / 2;
    const int side = 2 * (radius_px + w.half) + 1;
    const cv::Rect wanted(centre.x - radius_px - w.half, centre.y - radius_px - w.half, side, side);
    w.region = wanted & cv::Rect(0, 0, image.cols, image.rows);
    w.ok = w.region.width >= templ.cols + 2 && w.region.height >= templ.rows + 2;
    return w;
}

// The sub-pixel position from the costs around the minimum (`cost(x, y)`:
// the full cost at a map position), not ok on the border of the map.
template <typename CostAt>
void refine(PatchMatch& m, const Window& w, int map_cols, int map_rows, CostAt cost) {
    const cv::Point at = m.at;
    if (at.x == 0 || at.y == 0 || at.x == map_cols - 1 || at.y == map_rows - 1) return;
    auto c = [&](int x, int y) { return std::max(0.0, double(cost(x, y))); };
    const double centre = std::max(0.0, m.best_ssd);
    const double ox = parabola_vertex(c(at.x - 1, at.y), centre, c(at.x + 1, at.y));
    const double oy = parabola_vertex(c(at.x, at.y - 1), centre, c(at.x, at.y + 1));
    m.position = {w.region.x + w.half + at.x + ox, w.region.y + w.half + at.y + oy};
    m.ok = true;
}

template <typename Pixel>
PatchMatch full_map(const cv::Mat& image, const cv::Mat& templ, const Window& w, cv::Mat& ssd) {
    PatchMatch m;
    const Search<Pixel> s(image(w.region), templ);
    using Cost = typename Search<Pixel>::Cost;
    const Cost none = std::numeric_limits<Cost>::max();
    ssd.create(w.region.height - templ.rows + 1, w.region.width - templ.cols + 1, CV_32F);
    float best = std::numeric_limits<float>::infinity();
    for (int y = 0; y < ssd.rows; ++y) {
        float* row = ssd.ptr<float>(y);
        for (int x = 0; x < ssd.cols; ++x) {
            row[x] = float(s.cost(x, y, none));
            if (row[x] < best) {
                best = row[x];
                m.at = {x, y};
            }
        }
    }
    m.best_ssd = best;
    refine(m, w, ssd.cols, ssd.rows, [&](int x, int y) { return ssd.at<float>(y, x); });
    return m;
}

template <typename Pixel>
PatchMatch best_only(const cv::Mat& image, const cv::Mat& templ, const Window& w,
                     cv::Point first_guess) {
    PatchMatch m;
    const Search<Pixel> s(image(w.region), templ);
    using Cost = typename Search<Pixel>::Cost;
    const Cost none = std::numeric_limits<Cost>::max();
    const int cols = w.region.width - templ.cols + 1, rows = w.region.height - templ.rows + 1;
    // The guess in map coordinates, kept inside the map.
    const int gx = std::clamp(first_guess.x - w.region.x - w.half, 0, cols - 1);
    const int gy = std::clamp(first_guess.y - w.region.y - w.half, 0, rows - 1);
    // Costs are stored as float in the map of match_patch; compare the same values.
    float best = float(s.cost(gx, gy, none));
    m.at = {gx, gy};
    if constexpr (std::is_same_v<Pixel, float>) {
        f32_scan(s, cols, rows, &best, &m.at.x, &m.at.y);
    } else {
        for (int y = 0; y < rows; ++y)
            for (int x = 0; x < cols; ++x) {
                if (x == gx && y == gy) continue;
                // A sum stopped above the best is not the minimum; an equal one
                // is complete, and the first in raster order wins the tie.
                const Cost bound = Cost(best);
                const Cost c = s.cost(x, y, bound);
                if (c > bound) continue;
                const float v = float(c);
                if (v < best || (v == best && (y < m.at.y || (y == m.at.y && x < m.at.x)))) {
                    best = v;
                    m.at = {x, y};
                }
            }
    }
    m.best_ssd = best;
    refine(m, w, cols, rows, [&](int x, int y) { return float(s.cost(x, y, none)); });
    return m;
}

}  // namespace

PatchMatch match_patch(const cv::Mat& image, const cv::Mat& templ, cv::Point centre, int radius_px,
                       cv::Mat& ssd) {
    const Window w = clip_window(image, templ, centre, radius_px);
    if (!w.ok) return {};
    return image.type() == CV_8UC1 ? full_map<uchar>(image, templ, w, ssd)
                                   : full_map<float>(image, templ, w, ssd);
}

PatchMatch match_patch_best(const cv::Mat& image, const cv::Mat& templ, cv::Point centre,
                            int radius_px, cv::Point first_guess) {
    const Window w = clip_window(image, templ, centre, radius_px);
    if (!w.ok) return {};
    return image.type() == CV_8UC1 ? best_only<uchar>(image, templ, w, first_guess)
                                   : best_only<float>(image, templ, w, first_guess);
}

}  // namespace disstab
