#include "util/split_complex_dft.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <utility>

#include "util/cpu_dispatch.hpp"

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

namespace disstab {

namespace {

// Eight floats at a time (GCC's vector extension: AVX in the AVX2 clone,
// two SSE registers in the baseline's), or one.
typedef float Vec8 __attribute__((vector_size(32)));
template <class T>
inline __attribute__((always_inline)) T load(const float* p) {
    if constexpr (std::is_same_v<T, float>) {
        return *p;
    } else {
        T v;
        std::memcpy(&v, p, sizeof v);
        return v;
    }
}
template <class T>
inline __attribute__((always_inline)) void store(float* p, T v) {
    if constexpr (std::is_same_v<T, float>)
        *p = v;
    else
        std::memcpy(p, &v, sizeof v);
}

// Output t of a group: (cr + i ci) times the twiddle (wr + i wi).
template <class T>
inline __attribute__((always_inline)) void store_twiddled(float* yr, float* yi, T cr, T ci,
                                                          float wr, float wi) {
    store<T>(yr, cr * wr - ci * wi);
    store<T>(yi, cr * wi + ci * wr);
}

// The radix-P butterfly of one sample (or eight) of a group: terms at
// x + k ms, outputs at y + t L; w: the group's twiddles for t = 1..P-1.
template <int P, class T>
inline __attribute__((always_inline)) void butterfly(const float* xr, const float* xi, float* yr,
                                                     float* yi, std::size_t ms, std::size_t L,
                                                     const float* wr, const float* wi) {
    // exp(-2 pi i / P)'s constants
    constexpr float s3 = 0.866025403784438647f;                                 // sin(2 pi / 3)
    constexpr float c51 = 0.309016994374947424f, c52 = -0.809016994374947424f;  // cos(2 pi k / 5)
    constexpr float s51 = 0.951056516295153572f, s52 = 0.587785252292473129f;   // sin(2 pi k / 5)
    const T a0r = load<T>(xr), a0i = load<T>(xi);
    const T a1r = load<T>(xr + ms), a1i = load<T>(xi + ms);
    if constexpr (P == 2) {
        store<T>(yr, a0r + a1r);
        store<T>(yi, a0i + a1i);
        store_twiddled<T>(yr + L, yi + L, a0r - a1r, a0i - a1i, wr[0], wi[0]);
    } else if constexpr (P == 3) {
        const T a2r = load<T>(xr + 2 * ms), a2i = load<T>(xi + 2 * ms);
        const T tr = a1r + a2r, ti = a1i + a2i;
        const T dr = (a1r - a2r) * s3, di = (a1i - a2i) * s3;
        const T mr = a0r - 0.5f * tr, mi = a0i - 0.5f * ti;
        store<T>(yr, a0r + tr);
        store<T>(yi, a0i + ti);
        // A1 = m - i d, A2 = m + i d
        store_twiddled<T>(yr + L, yi + L, mr + di, mi - dr, wr[0], wi[0]);
        store_twiddled<T>(yr + 2 * L, yi + 2 * L, mr - di, mi + dr, wr[1], wi[1]);
    } else if constexpr (P == 4) {
        const T a2r = load<T>(xr + 2 * ms), a2i = load<T>(xi + 2 * ms);
        const T a3r = load<T>(xr + 3 * ms), a3i = load<T>(xi + 3 * ms);
        const T t0r = a0r + a2r, t0i = a0i + a2i;
        const T t1r = a0r - a2r, t1i = a0i - a2i;
        const T t2r = a1r + a3r, t2i = a1i + a3i;
        const T t3r = a1r - a3r, t3i = a1i - a3i;
        store<T>(yr, t0r + t2r);
        store<T>(yi, t0i + t2i);
        // A1 = t1 - i t3, A2 = t0 - t2, A3 = t1 + i t3
        store_twiddled<T>(yr + L, yi + L, t1r + t3i, t1i - t3r, wr[0], wi[0]);
        store_twiddled<T>(yr + 2 * L, yi + 2 * L, t0r - t2r, t0i - t2i, wr[1], wi[1]);
        store_twiddled<T>(yr + 3 * L, yi + 3 * L, t1r - t3i, t1i + t3r, wr[2], wi[2]);
    } else {
        static_assert(P == 5);
        const T a2r = load<T>(xr + 2 * ms), a2i = load<T>(xi + 2 * ms);
        const T a3r = load<T>(xr + 3 * ms), a3i = load<T>(xi + 3 * ms);
        const T a4r = load<T>(xr + 4 * ms), a4i = load<T>(xi + 4 * ms);
        const T s1r = a1r + a4r, s1i = a1i + a4i;
        const T s2r = a2r + a3r, s2i = a2i + a3i;
        const T d1r = a1r - a4r, d1i = a1i - a4i;
        const T d2r = a2r - a3r, d2i = a2i - a3i;
        store<T>(yr, a0r + s1r + s2r);
        store<T>(yi, a0i + s1i + s2i);
        const T e1r = a0r + c51 * s1r + c52 * s2r, e1i = a0i + c51 * s1i + c52 * s2i;
        const T e2r = a0r + c52 * s1r + c51 * s2r, e2i = a0i + c52 * s1i + c51 * s2i;
        const T f1r = s51 * d1r + s52 * d2r, f1i = s51 * d1i + s52 * d2i;
        const T f2r = s52 * d1r - s51 * d2r, f2i = s52 * d1i - s51 * d2i;
        // A1 = e1 - i f1, A2 = e2 - i f2, A3 = e2 + i f2, A4 = e1 + i f1
        store_twiddled<T>(yr + L, yi + L, e1r + f1i, e1i - f1r, wr[0], wi[0]);
        store_twiddled<T>(yr + 2 * L, yi + 2 * L, e2r + f2i, e2i - f2r, wr[1], wi[1]);
        store_twiddled<T>(yr + 3 * L, yi + 3 * L, e2r - f2i, e2i + f2r, wr[2], wi[2]);
        store_twiddled<T>(yr + 4 * L, yi + 4 * L, e1r - f1i, e1i + f1r, wr[3], wi[3]);
    }
}

// One Stockham stage of radix P over `m` groups (Van Loan 1992, the
// transposed Stockham form): input group q, term r at x + (q + r m) L;
// output term t of group q at y + (P q + t) L, multiplied by the stage's
// twiddle w^(q t). L = (the product of the earlier radices) x batch
// contiguous floats, the same operations on each, eight at a time.
template <int P>
DISSTAB_AVX2_CLONES void stage(int m, int L, const float* xr, const float* xi, float* yr, float* yi,
                               const float* twr, const float* twi) {
    const std::size_t Ls = std::size_t(L), ms = std::size_t(m) * Ls;
    for (int q = 0; q < m; ++q) {
        const std::size_t in = std::size_t(q) * Ls, out = std::size_t(P) * q * Ls;
        const float* wr = twr + q * (P - 1);
        const float* wi = twi + q * (P - 1);
        std::size_t i = 0;
        for (; i + 8 <= Ls; i += 8)
            butterfly<P, Vec8>(xr + in + i, xi + in + i, yr + out + i, yi + out + i, ms, Ls, wr,
                               wi);
        for (; i < Ls; ++i)
            butterfly<P, float>(xr + in + i, xi + in + i, yr + out + i, yi + out + i, ms, Ls, wr,
                                wi);
    }
}

// dst (cols x rows) = src (rows x cols) transposed: blocks of 4 x 4 in
// SSE registers, the edges that do not fill one sample by sample.
void transpose(const float* src, float* dst, int rows, int cols) {
    const int rows4 = rows & ~3, cols4 = cols & ~3;
#if defined(__SSE2__)
    for (int y = 0; y < rows4; y += 4)
        for (int x = 0; x < cols4; x += 4) {
            const float* s = src + std::size_t(y) * cols + x;
            __m128 r0 = _mm_loadu_ps(s), r1 = _mm_loadu_ps(s + cols);
            __m128 r2 = _mm_loadu_ps(s + 2 * cols), r3 = _mm_loadu_ps(s + 3 * cols);
            _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
            float* d = dst + std::size_t(x) * rows + y;
            _mm_storeu_ps(d, r0);
            _mm_storeu_ps(d + rows, r1);
            _mm_storeu_ps(d + 2 * rows, r2);
            _mm_storeu_ps(d + 3 * rows, r3);
        }
#else
    for (int y = 0; y < rows4; ++y)
        for (int x = 0; x < cols4; ++x)
            dst[std::size_t(x) * rows + y] = src[std::size_t(y) * cols + x];
#endif
    for (int y = 0; y < rows; ++y)
        for (int x = y < rows4 ? cols4 : 0; x < cols; ++x)
            dst[std::size_t(x) * rows + y] = src[std::size_t(y) * cols + x];
}

}  // namespace

SplitComplexDft2D::Plan1D SplitComplexDft2D::plan(int n) {
    CV_Assert(n >= 1);
    Plan1D p;
    p.n = n;
    int rest = n;
    // Radix 4 where it can, then 2, 3 and 5: the fewest passes over the data.
    while (rest % 4 == 0) p.radices.push_back(4), rest /= 4;
    while (rest % 2 == 0) p.radices.push_back(2), rest /= 2;
    while (rest % 3 == 0) p.radices.push_back(3), rest /= 3;
    while (rest % 5 == 0) p.radices.push_back(5), rest /= 5;
    CV_Assert(rest == 1);  // a product of 2, 3 and 5
    int n_stage = n;
    for (int radix : p.radices) {
        const int m = n_stage / radix;
        std::vector<float> re(std::size_t(m) * (radix - 1)), im(re.size());
        for (int q = 0; q < m; ++q)
            for (int t = 1; t < radix; ++t) {
                // q t < n_stage: the angle in double, once, rounded to float.
                const double a = -2.0 * CV_PI * double(q * t) / n_stage;
                re[q * (radix - 1) + t - 1] = float(std::cos(a));
                im[q * (radix - 1) + t - 1] = float(std::sin(a));
            }
        p.twiddle_re.push_back(std::move(re));
        p.twiddle_im.push_back(std::move(im));
        n_stage = m;
    }
    return p;
}

void SplitComplexDft2D::transform_batched(const Plan1D& plan, int batch, float* re, float* im,
                                          float* tmp_re, float* tmp_im) {
    float *xr = re, *xi = im, *yr = tmp_re, *yi = tmp_im;
    int n_stage = plan.n, s = 1;
    for (std::size_t k = 0; k < plan.radices.size(); ++k) {
        const int p = plan.radices[k], m = n_stage / p, L = s * batch;
        const float* twr = plan.twiddle_re[k].data();
        const float* twi = plan.twiddle_im[k].data();
        switch (p) {
            case 2:
                stage<2>(m, L, xr, xi, yr, yi, twr, twi);
                break;
            case 3:
                stage<3>(m, L, xr, xi, yr, yi, twr, twi);
                break;
            case 4:
                stage<4>(m, L, xr, xi, yr, yi, twr, twi);
                break;
            default:
                stage<5>(m, L, xr, xi, yr, yi, twr, twi);
                break;
        }
        std::swap(xr, yr);
        std::swap(xi, yi);
        n_stage = m;
        s *= p;
    }
    if (xr != re) {
        const std::size_t bytes = std::size_t(plan.n) * batch * sizeof(float);
        std::memcpy(re, xr, bytes);
        std::memcpy(im, xi, bytes);
    }
}

SplitComplexDft2D::SplitComplexDft2D(cv::Size size)
    : size_(size), along_rows_(plan(size.height)), along_cols_(plan(size.width)) {
    const std::size_t n = std::size_t(size.area());
    image_re_.assign(n, 0.0f);
    image_im_.assign(n, 0.0f);
    spectrum_re_.assign(n, 0.0f);
    spectrum_im_.assign(n, 0.0f);
    tmp_re_.assign(n, 0.0f);
    tmp_im_.assign(n, 0.0f);
}

void SplitComplexDft2D::forward() {
    const int rows = size_.height, cols = size_.width;
    // Down the columns: sample y of column x at [y * cols + x].
    transform_batched(along_rows_, cols, image_re(), image_im(), tmp_re_.data(), tmp_im_.data());
    transpose(image_re(), spectrum_re(), rows, cols);
    transpose(image_im(), spectrum_im(), rows, cols);
    // Along the rows, now columns of the transposed plane.
    transform_batched(along_cols_, rows, spectrum_re(), spectrum_im(), tmp_re_.data(),
                      tmp_im_.data());
}

void SplitComplexDft2D::inverse() {
    const int rows = size_.height, cols = size_.width;
    // The forward transform with the planes exchanged is the inverse.
    transform_batched(along_cols_, rows, spectrum_im(), spectrum_re(), tmp_im_.data(),
                      tmp_re_.data());
    transpose(spectrum_re(), image_re(), cols, rows);
    transpose(spectrum_im(), image_im(), cols, rows);
    transform_batched(along_rows_, cols, image_im(), image_re(), tmp_im_.data(), tmp_re_.data());
}

}  // namespace disstab
