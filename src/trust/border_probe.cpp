#include "trust/border_probe.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>

#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "trust/motion_trust.hpp"
#include "util/correlation_peak.hpp"
#include "util/spectral_lowpass.hpp"
#include "warp/affine_compensator.hpp"

namespace disstab {

namespace border_probe_detail {

// What convertTo(CV_32F), cv::mean and `-=` make of an 8-bit patch, in one
// pass instead of three: the grey levels are integers, so their sum is
// exact in any order and the mean is cv::mean's (the sum times 1 / n, in
// double); `-=` subtracts it rounded to float, as cv::subtract converts a
// scalar to the array's depth. tests/core/trust/test_border_probe.cpp
// compares the two on random patches.
void zero_mean_float(const cv::Mat& grey, cv::Mat& out) {
    CV_Assert(grey.type() == CV_8UC1 && out.type() == CV_32FC1 && out.size() == grey.size());
    std::int64_t sum = 0;
    for (int y = 0; y < grey.rows; ++y) {
        const uchar* g = grey.ptr<uchar>(y);
        int x = 0;
#if defined(__SSE2__)
        __m128i acc = _mm_setzero_si128();
        for (; x + 16 <= grey.cols; x += 16)
            acc = _mm_add_epi64(
                acc, _mm_sad_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(g + x)),
                                  _mm_setzero_si128()));
        sum += _mm_cvtsi128_si64(acc) + _mm_cvtsi128_si64(_mm_unpackhi_epi64(acc, acc));
#endif
        for (; x < grey.cols; ++x) sum += g[x];
    }
    const double n = double(grey.total());
    const float mean = float(double(sum) * (1.0 / n));
    for (int y = 0; y < grey.rows; ++y) {
        const uchar* g = grey.ptr<uchar>(y);
        float* o = out.ptr<float>(y);
        int x = 0;
#if defined(__SSE2__)
        const __m128 m = _mm_set1_ps(mean);
        const __m128i zero = _mm_setzero_si128();
        for (; x + 8 <= grey.cols; x += 8) {
            const __m128i v16 =
                _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(g + x)), zero);
            _mm_storeu_ps(o + x, _mm_sub_ps(_mm_cvtepi32_ps(_mm_unpacklo_epi16(v16, zero)), m));
            _mm_storeu_ps(o + x + 4, _mm_sub_ps(_mm_cvtepi32_ps(_mm_unpackhi_epi16(v16, zero)), m));
        }
#endif
        for (; x < grey.cols; ++x) o[x] = float(g[x]) - mean;
    }
}

// cv::phaseCorrelate(a, b)'s result from r, the whitened surface of
// b * conj(a) (scaled by 1 / (rows cols)): cv::phaseCorrelate transforms
// a * conj(b) (r reflected through the origin), unscaled, shifts it
// circularly by (cols / 2, rows / 2) (rounded down; OpenCV 4.6's fftShift),
// takes the weighted centroid of the 5 x 5 samples about the maximum
// (clipped at the surface's edges, not wrapped) and returns (cols / 2,
// rows / 2) less the centroid; the response is the 5 x 5 sum over rows
// cols. Here the samples are read where the shift would have put them.
cv::Point2d whitened_peak_shift(const cv::Mat& r, double& response) {
    CV_Assert(r.type() == CV_32FC1);
    const int M = r.rows, N = r.cols;
    // The shifted surface's sample (x, y): r at minus the sample shifted there.
    auto shifted = [&](int x, int y) {
        return r.at<float>((M - (y + M - M / 2) % M) % M, (N - (x + N - N / 2) % N) % N);
    };
    cv::Point at;
    cv::minMaxLoc(r, nullptr, nullptr, nullptr, &at);
    const int px = ((N - at.x) % N + N / 2) % N, py = ((M - at.y) % M + M / 2) % M;
    double cx = 0, cy = 0, sum = 0;
    for (int y = std::max(0, py - 2); y <= std::min(M - 1, py + 2); ++y)
        for (int x = std::max(0, px - 2); x <= std::min(N - 1, px + 2); ++x) {
            const double v = shifted(x, y);
            cx += x * v;
            cy += y * v;
            sum += v;
        }
    response = sum;
    sum += DBL_EPSILON;
    return {N / 2.0 - cx / sum, M / 2.0 - cy / sum};
}

}  // namespace border_probe_detail

// The patches keep their sizes from frame to frame: so do their padded
// buffers and windows. cv::phaseCorrelate zero-pads its inputs and the
// window to cv::getOptimalDFTSize with copyMakeBorder on every call;
// handed inputs of that size already (the patch in the top-left corner,
// zeros around it, the window padded the same way once) it pads nothing
// and computes on the very same arrays, so its result is the same to the
// bit.
BorderProbe::PatchScratch& BorderProbe::scratch(cv::Size size) {
    for (auto& p : scratch_)
        if (p.size == size) return p;
    scratch_.emplace_back();
    PatchScratch& p = scratch_.back();
    p.size = size;
    const int m = cv::getOptimalDFTSize(size.height), n = cv::getOptimalDFTSize(size.width);
    cv::Mat win;
    cv::createHanningWindow(win, size, CV_32F);
    cv::copyMakeBorder(win, p.window, 0, m - size.height, 0, n - size.width, cv::BORDER_CONSTANT,
                       cv::Scalar::all(0));
    p.a = cv::Mat::zeros(m, n, CV_32F);
    p.b = cv::Mat::zeros(m, n, CV_32F);
    return p;
}

// Gaussian weights (sigma cycles/px) of a dft_size spectrum, transposed
// as correlate()'s spectra are; kept per size and sigma.
const BorderProbe::Lowpass& BorderProbe::lowpass(cv::Size dft_size, double sigma) {
    for (const Lowpass& l : lowpasses_)
        if (l.size == dft_size && l.sigma == sigma) return l;
    if (lowpasses_.size() >= 32) lowpasses_.clear();  // a few sizes x sigmas in practice
    Lowpass l;
    l.size = dft_size;
    l.sigma = sigma;
    cv::transpose(gaussian_spectrum_lowpass(dft_size, sigma), l.weights_t);
    lowpasses_.push_back(std::move(l));
    return lowpasses_.back();
}

// Phase correlation of two zero-mean patches under a Hanning window, its
// normalised cross-power spectrum low-passed by a Gaussian and the peak
// located by a Gaussian fit (Kuglin & Hines 1975; the low-pass and the fit
// as method=phase has them), for faint patches and blurred frames (check()).
// There cv::phaseCorrelate falls short: its sub-pixel step, a weighted
// centroid on the raw peak, is biased towards the integer peak by up to
// 0.2 px, and the ring measures residuals near zero, where that bias pulls
// it back to the estimate; on the plain, noisy background of the
// large-object-plain profile, where the ring replaces the estimate on
// nearly every frame, the whitened spectrum's noisy high frequencies cost
// as much again (0.40 against 0.30 px RMS for the ring alone, 150 frames).
//
// The two patches are real, and so are the two surfaces (the low-passed
// one and the whitened one, which decides the response): each pair goes
// through one complex transform, a + i b forward and the two surfaces'
// spectra C + i R back (split by the spectra's conjugate symmetry), by
// src/util/split_complex_dft, in place of cv::dft's four real transforms,
// which were a fifth of the default's instructions per frame
// (docs/performance.md, issue 14). The same sums to float rounding.
cv::Point2d BorderProbe::correlate(PatchScratch& p, bool low_pass, double sigma, double& response) {
    // p.a and p.b are the patches at their DFT size, zeros around them.
    const cv::Size dft_size = p.a.size();
    const int M = dft_size.height, N = dft_size.width;
    if (!p.dft) {
        p.dft.emplace(dft_size);
        p.cross_re.assign(std::size_t(M) * N, 0.0f);
        p.cross_im.assign(std::size_t(M) * N, 0.0f);
    }
    SplitComplexDft2D& f = *p.dft;
    for (int y = 0; y < M; ++y) {
        const float* a = p.a.ptr<float>(y);
        const float* b = p.b.ptr<float>(y);
        const float* w = p.window.ptr<float>(y);
        float* zr = f.image_re() + std::size_t(y) * N;
        float* zi = f.image_im() + std::size_t(y) * N;
        for (int x = 0; x < N; ++x) {
            zr[x] = a[x] * w[x];
            zi[x] = b[x] * w[x];
        }
    }
    f.forward();
    // (Without the low-pass, C is not needed: its weights are zero.)
    const Lowpass* lp = low_pass ? &lowpass(dft_size, sigma) : nullptr;
    if (!lp && no_weights_.size() < std::size_t(M)) no_weights_.assign(std::size_t(M), 0.0f);
    // The spectrum Z of a + i b, transposed: bin (ky, kx) at [kx M + ky].
    // With Z' = conj(Z(-k)): A = (Z + Z') / 2, B = (Z - Z') / 2i, and the
    // cross-power spectrum b * conj(a) peaks at the shift of b relative to
    // a; its normalised form R, and C = R times the low-pass. Both are the
    // spectra of real surfaces: C + i R transforms back to c + i r.
    // (The factors 1/2 and 1/4 go in the normalisation; 1 / (M N), the
    // inverse's scale, goes in with it.)
    const float* zr = f.spectrum_re();
    const float* zi = f.spectrum_im();
    const float scale = 1.0f / float(M * N);
    mirror_re_.resize(M);
    mirror_im_.resize(M);
    for (int kx = 0; kx < N; ++kx) {
        const int mx = kx == 0 ? 0 : N - kx;
        const float* rr = zr + std::size_t(kx) * M;
        const float* ri = zi + std::size_t(kx) * M;
        const float* mr_row = zr + std::size_t(mx) * M;
        const float* mi_row = zi + std::size_t(mx) * M;
        mirror_re_[0] = mr_row[0];
        mirror_im_[0] = mi_row[0];
        for (int ky = 1; ky < M; ++ky) {
            mirror_re_[ky] = mr_row[M - ky];
            mirror_im_[ky] = mi_row[M - ky];
        }
        const float* __restrict mr = mirror_re_.data();
        const float* __restrict mi = mirror_im_.data();
        const float* __restrict w = lp ? lp->weights_t.ptr<float>(kx) : no_weights_.data();
        float* __restrict yr = p.cross_re.data() + std::size_t(kx) * M;
        float* __restrict yi = p.cross_im.data() + std::size_t(kx) * M;
        int ky = 0;
#if defined(__SSE2__)
        // Four bins at a time: the scalar loop's operations, lane by lane.
        const __m128 zero = _mm_setzero_ps(), vscale = _mm_set1_ps(scale);
        for (; ky + 4 <= M; ky += 4) {
            const __m128 zr4 = _mm_loadu_ps(rr + ky), zi4 = _mm_loadu_ps(ri + ky);
            const __m128 mr4 = _mm_loadu_ps(mr + ky), mi4 = _mm_loadu_ps(mi + ky);
            const __m128 ar = _mm_add_ps(zr4, mr4), ai = _mm_sub_ps(zi4, mi4);
            const __m128 br = _mm_add_ps(zi4, mi4), bi = _mm_sub_ps(mr4, zr4);
            const __m128 re = _mm_add_ps(_mm_mul_ps(br, ar), _mm_mul_ps(bi, ai));
            const __m128 im = _mm_sub_ps(_mm_mul_ps(bi, ar), _mm_mul_ps(br, ai));
            const __m128 mag = _mm_sqrt_ps(_mm_add_ps(_mm_mul_ps(re, re), _mm_mul_ps(im, im)));
            const __m128 inv = _mm_and_ps(_mm_div_ps(vscale, mag), _mm_cmpgt_ps(mag, zero));
            const __m128 nr = _mm_mul_ps(re, inv), ni = _mm_mul_ps(im, inv);
            const __m128 w4 = _mm_loadu_ps(w + ky);
            _mm_storeu_ps(yr + ky, _mm_sub_ps(_mm_mul_ps(nr, w4), ni));
            _mm_storeu_ps(yi + ky, _mm_add_ps(_mm_mul_ps(ni, w4), nr));
        }
#endif
        for (; ky < M; ++ky) {
            const float ar = rr[ky] + mr[ky], ai = ri[ky] - mi[ky];  // 2 A
            const float br = ri[ky] + mi[ky], bi = mr[ky] - rr[ky];  // 2 B
            const float re = br * ar + bi * ai;                      // 4 b conj(a)
            const float im = bi * ar - br * ai;
            const float mag = std::sqrt(re * re + im * im);
            const float inv = mag > 0 ? scale / mag : 0.0f;
            const float nr = re * inv, ni = im * inv;      // R
            const float cr = nr * w[ky], ci = ni * w[ky];  // C
            yr[ky] = cr - ni;                              // C + i R
            yi[ky] = ci + nr;
        }
    }
    std::copy(p.cross_re.begin(), p.cross_re.end(), f.spectrum_re());
    std::copy(p.cross_im.begin(), p.cross_im.end(), f.spectrum_im());
    f.inverse();
    const cv::Mat surface(dft_size, CV_32F, f.image_re());
    const cv::Mat raw_surface(dft_size, CV_32F, f.image_im());
    if (!low_pass) return border_probe_detail::whitened_peak_shift(raw_surface, response);
    // Whether the patch has a say is decided as cv::phaseCorrelate decides
    // it, on the whitened surface: the sum of its 5x5 samples about its
    // peak (1 for identical patches), for which min_response was
    // calibrated. (931aa43 measured the low-passed peak against its ideal
    // instead; that was not what made two of the shared clips' outputs
    // shakier than the input: with this measure they were as shaky.)
    {
        cv::Point raw_at;
        cv::minMaxLoc(raw_surface, nullptr, nullptr, nullptr, &raw_at);
        const int RW = raw_surface.cols, RH = raw_surface.rows;
        double sum = 0;
        for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx)
                sum += raw_surface.at<float>((raw_at.y + dy + RH) % RH, (raw_at.x + dx + RW) % RW);
        response = std::clamp(sum, 0.0, 1.0);
    }
    return circular_peak(surface).shift_px;
}

BorderVerdict BorderProbe::check(const cv::Mat& prev_grey, const cv::Mat& curr_grey,
                                 const RigidTransform& motion, double blur_motion_px) {
    BorderVerdict v;
    if (!options_.enabled) return v;
    // The analysis frames: 8-bit luma, one size (src/stabilizer.cpp).
    CV_Assert(prev_grey.type() == CV_8UC1 && curr_grey.type() == CV_8UC1 &&
              prev_grey.size() == curr_grey.size());
    const cv::Size size = curr_grey.size();
    const cv::Point2d c = frame_centre(size);
    // The ring hugs the frame's edges, where a large object is least likely.
    // The warped previous frame has no pixels there where the motion brought
    // in what was outside it: those are filled with the patch's mean, flat,
    // so they carry no structure that could correlate (with the frame edge
    // they would, at the estimate's motion).
    const int inset = 1;
    const int t =
        std::max(options_.min_patch_px,
                 int(std::lround(options_.ring_fraction * std::min(size.width, size.height))));
    const int w = size.width - 2 * inset, h = size.height - 2 * inset;
    if (w < 4 * t || h < 4 * t) return v;
    // Only the ring is warped: each patch's pixels of what cv::warpAffine
    // (bilinear, constant border) makes of the whole previous frame, bit for
    // bit, by the project's warp at the patch's place (src/warp/), and the
    // patch's holes as cv::warpAffine's nearest-neighbour warp of an all-255
    // frame has them. The whole frame's two warps were a quarter of the
    // default's instructions at 640x480 (docs/performance.md, issue 14).
    const cv::Matx23d m = to_matrix(motion, c);
    cv::Matx23d inv;
    cv::invertAffineTransform(m, inv);
    const int x0 = inset, y0 = inset, xm = inset + w / 2, ym = inset + h / 2;
    const cv::Rect patches[8] = {
        {x0, y0, w / 2, t},
        {xm, y0, w - w / 2, t},  // top
        {x0, y0 + h - t, w / 2, t},
        {xm, y0 + h - t, w - w / 2, t},  // bottom
        {x0, y0 + t, t, h / 2 - t},
        {x0, ym, t, h - h / 2 - t},  // left
        {x0 + w - t, y0 + t, t, h / 2 - t},
        {x0 + w - t, ym, t, h - h / 2 - t},  // right
    };
    // Scratch for the largest patch; each patch warps into its corner.
    const cv::Size largest(std::max(t, w - w / 2), std::max(t, h - h / 2 - t));
    if (warped_.size() != largest) {
        warped_.create(largest, CV_8U);
        valid_.create(largest, CV_8U);
    }
    // Motion blur: frames that moved blur_motion_px are smeared over up to
    // a shutter's share of it, each its own way (the shake turns between
    // them); above ~1 / (blur length) cycles/px the phases say where the
    // smears went, not the scene. On 10 fps extreme shake (8-18 analysis px
    // between frames, a half-frame shutter) the ring at the fixed low-pass
    // saw 0.6-1.4 px of such residual and replaced the estimate on 15 of
    // 150 frames; low-passed at blur_lowpass_px_cycles / motion, on none.
    // The quantisation keeps the weights cached.
    double sigma = options_.peak_sigma;
    if (options_.blur_lowpass_px_cycles > 0 && blur_motion_px > 0)
        sigma = std::min(sigma, options_.blur_lowpass_px_cycles / blur_motion_px);
    sigma = std::max(options_.min_blur_sigma, 0.005 * std::round(sigma / 0.005));
    const bool blurred = sigma < options_.peak_sigma;
    shifts_.clear();
    // The texture test first, for all patches: it says how many can still
    // have a say. Once too few are left for min_agreeing, the border cannot
    // have a say whatever the rest measure, and their phase correlations
    // (four fifths of the check) are not done: on a picture the ring cannot
    // follow (noise, a cut) half of them are saved, and the verdict is the
    // same (no say; `usable` then counts the patches measured so far).
    bool textured[8];
    double stddev[8];
    int open = 0;
    for (int i = 0; i < 8; ++i) {
        const cv::Rect& r = patches[i];
        textured[i] = false;
        if (r.width < 8 || r.height < 8) continue;
        cv::Scalar mean, dev;
        cv::meanStdDev(curr_grey(r), mean, dev);
        stddev[i] = dev[0];
        textured[i] = !(dev[0] < options_.min_stddev_grey);
        open += textured[i];
    }
    for (int i = 0; i < 8; ++i) {
        if (!textured[i]) continue;
        if (int(shifts_.size()) + open < options_.min_agreeing) break;
        --open;  // this one is decided now
        const cv::Rect& r = patches[i];
        cv::Mat valid = valid_(cv::Rect({0, 0}, r.size()));
        // Holes only near the frame's edges after a large motion: where
        // the patch's corners land inside, there are none (the mask is
        // needed only for holes).
        int holes = 0;
        if (!covers_region(size, inv, r)) {
            coverage_c1(size, valid, inv, r.tl());
            holes = r.area() - cv::countNonZero(valid);
        }
        if (holes * 2 > r.area()) continue;
        cv::Mat warped = warped_(cv::Rect({0, 0}, r.size()));
        warp_affine_c1(prev_grey, warped, inv, r.tl(), cv::BORDER_CONSTANT, cv::Scalar(0));
        PatchScratch& p = scratch(r.size());
        cv::Mat a = p.a(cv::Rect({0, 0}, r.size())), b = p.b(cv::Rect({0, 0}, r.size()));
        // Zero mean: the window times a grey level of 170 is a bump that is
        // the same in both patches, a peak at zero shift that outweighs a
        // faint texture's.
        if (holes > 0) {
            warped.convertTo(a, CV_32F);
            a.setTo(cv::mean(a, valid), valid == 0);
            a -= cv::mean(a)[0];
        } else {
            border_probe_detail::zero_mean_float(warped, a);
        }
        border_probe_detail::zero_mean_float(curr_grey(r), b);
        double response = 0.0;
        // warped(p) ~ curr(p + s): the border moved by s more than the
        // estimate says.
        // The low-passed correlation where the whitened spectrum is mostly
        // noise (a faint patch) or blur (a large motion); elsewhere
        // cv::phaseCorrelate's measure, whose whitened spectrum weighs a real scene's
        // fine texture as much as its smooth shading: with the low-pass on
        // every patch the ring's residuals on the shared real clips moved by
        // tenths of a pixel on frames with neither, and 19 of their 50
        // clip-method outputs got shakier, two of them shakier than the
        // input (docs/results.md, "Issue 12 at 931aa43").
        const bool low_pass = blurred || stddev[i] < options_.faint_stddev_grey;
        const cv::Point2d s = correlate(p, low_pass, sigma, response);
        if (!(response >= options_.min_response) || !std::isfinite(s.x) || !std::isfinite(s.y))
            continue;
        if (std::fabs(s.x) > 0.4 * r.width || std::fabs(s.y) > 0.4 * r.height) continue;
        shifts_.points.emplace_back(r.x + 0.5 * (r.width - 1), r.y + 0.5 * (r.height - 1));
        shifts_.flows.push_back(s);
    }
    v.usable = int(shifts_.size());
    if (v.usable < options_.min_agreeing) return v;
    // The residual the most patches agree on: every pair of patches
    // proposes a rigid motion (a residual rotation shifts opposite sides of
    // the ring in opposite directions), counted against all patches; the
    // agreeing ones are then fitted together.
    int best = -1;
    std::vector<int> members;
    std::vector<int> agree;
    RigidTransform r;
    for (int i = 0; i < v.usable; ++i) {
        for (int j = i + 1; j < v.usable; ++j) {
            const RigidTransform t = fit_rigid_least_squares(shifts_, c, {}, {i, j});
            agree.clear();
            for (int k = 0; k < v.usable; ++k)
                if (rigid_residual(shifts_, k, t, c) <= options_.tolerance_px) agree.push_back(k);
            if (int(agree.size()) > best) {
                best = int(agree.size());
                members = agree;
                r = t;
            }
        }
    }
    if (best < options_.min_agreeing) return v;
    r = fit_rigid_least_squares(shifts_, c, {}, members);
    v.agreeing = best;
    v.has_say = true;
    v.residual = r;
    v.residual_px = corner_distance_px(r, {}, size);
    return v;
}

}  // namespace disstab
