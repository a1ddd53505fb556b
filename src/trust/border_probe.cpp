#include "trust/border_probe.hpp"

#include <algorithm>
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
    p.cross = cv::Mat::zeros(m, n, CV_32FC2);
    p.raw_cross = cv::Mat::zeros(m, n, CV_32FC2);
    return p;
}

// Gaussian weights (sigma cycles/px) of a dft_size spectrum, DFT layout;
// kept per size and sigma.
const BorderProbe::Lowpass& BorderProbe::lowpass(cv::Size dft_size, double sigma) {
    for (const Lowpass& l : lowpasses_)
        if (l.size == dft_size && l.sigma == sigma) return l;
    if (lowpasses_.size() >= 32) lowpasses_.clear();  // a few sizes x sigmas in practice
    Lowpass l;
    l.size = dft_size;
    l.sigma = sigma;
    l.weights = gaussian_spectrum_lowpass(dft_size, sigma);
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
cv::Point2d BorderProbe::correlate(PatchScratch& p, double sigma, double& response) {
    // p.a and p.b are the patches at their DFT size, zeros around them.
    const cv::Size dft_size = p.a.size();
    cv::multiply(p.a, p.window, p.padded_a);
    cv::multiply(p.b, p.window, p.padded_b);
    cv::dft(p.padded_a, p.spectrum_a, cv::DFT_COMPLEX_OUTPUT);
    cv::dft(p.padded_b, p.spectrum_b, cv::DFT_COMPLEX_OUTPUT);
    const Lowpass& lp = lowpass(dft_size, sigma);
    // The inverse DFTs below are complex-to-real: cv::idft reads only the
    // columns 0..n/2 of their input (the rest is the conjugate mirror of
    // those, and is never read: tests/core/trust/test_border_probe.cpp), so
    // the cross-power spectra are made there only; the other columns stay
    // the zeros scratch() put there. Four bins at a time in SSE2: each lane
    // does the scalar loop's float operations in its order (no fused
    // multiply-add on the x86-64 baseline; sqrt and division are correctly
    // rounded), so the spectra are the same to the bit.
    const int half = dft_size.width / 2 + 1;
    for (int y = 0; y < dft_size.height; ++y) {
        const float* fa = p.spectrum_a.ptr<float>(y);
        const float* fb = p.spectrum_b.ptr<float>(y);
        const float* w = lp.weights.ptr<float>(y);
        float* c = p.cross.ptr<float>(y);
        float* raw = p.raw_cross.ptr<float>(y);
        int x = 0;
#if defined(__SSE2__)
        const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
        for (; x + 4 <= half; x += 4) {
            const __m128 a0 = _mm_loadu_ps(fa + 2 * x), a1 = _mm_loadu_ps(fa + 2 * x + 4);
            const __m128 b0 = _mm_loadu_ps(fb + 2 * x), b1 = _mm_loadu_ps(fb + 2 * x + 4);
            const __m128 ar = _mm_shuffle_ps(a0, a1, _MM_SHUFFLE(2, 0, 2, 0));
            const __m128 ai = _mm_shuffle_ps(a0, a1, _MM_SHUFFLE(3, 1, 3, 1));
            const __m128 br = _mm_shuffle_ps(b0, b1, _MM_SHUFFLE(2, 0, 2, 0));
            const __m128 bi = _mm_shuffle_ps(b0, b1, _MM_SHUFFLE(3, 1, 3, 1));
            const __m128 re = _mm_add_ps(_mm_mul_ps(br, ar), _mm_mul_ps(bi, ai));
            const __m128 im = _mm_sub_ps(_mm_mul_ps(bi, ar), _mm_mul_ps(br, ai));
            const __m128 mag = _mm_sqrt_ps(_mm_add_ps(_mm_mul_ps(re, re), _mm_mul_ps(im, im)));
            const __m128 inv = _mm_and_ps(_mm_div_ps(one, mag), _mm_cmpgt_ps(mag, zero));
            const __m128 rre = _mm_mul_ps(re, inv), rim = _mm_mul_ps(im, inv);
            const __m128 wx = _mm_loadu_ps(w + x);
            const __m128 cre = _mm_mul_ps(rre, wx), cim = _mm_mul_ps(rim, wx);
            _mm_storeu_ps(raw + 2 * x, _mm_unpacklo_ps(rre, rim));
            _mm_storeu_ps(raw + 2 * x + 4, _mm_unpackhi_ps(rre, rim));
            _mm_storeu_ps(c + 2 * x, _mm_unpacklo_ps(cre, cim));
            _mm_storeu_ps(c + 2 * x + 4, _mm_unpackhi_ps(cre, cim));
        }
#endif
        for (; x < half; ++x) {
            // b * conj(a): peaks at the shift of b relative to a.
            const float ar = fa[2 * x], ai = fa[2 * x + 1], br = fb[2 * x], bi = fb[2 * x + 1];
            const float re = br * ar + bi * ai;
            const float im = bi * ar - br * ai;
            const float mag = std::sqrt(re * re + im * im);
            const float inv = mag > 0 ? 1.0f / mag : 0.0f;
            c[2 * x] = re * inv * w[x];
            c[2 * x + 1] = im * inv * w[x];
            raw[2 * x] = re * inv;
            raw[2 * x + 1] = im * inv;
        }
    }
    cv::idft(p.cross, p.surface, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
    // Whether the patch has a say is decided as cv::phaseCorrelate decides
    // it, on the whitened surface: the sum of its 5x5 samples about its
    // peak (1 for identical patches), for which min_response was
    // calibrated. (931aa43 measured the low-passed peak against its ideal
    // instead; that was not what made two of the shared clips' outputs
    // shakier than the input: with this measure they were as shaky.)
    cv::idft(p.raw_cross, p.raw_surface, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
    {
        cv::Point raw_at;
        cv::minMaxLoc(p.raw_surface, nullptr, nullptr, nullptr, &raw_at);
        const int RW = p.raw_surface.cols, RH = p.raw_surface.rows;
        double sum = 0;
        for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx)
                sum +=
                    p.raw_surface.at<float>((raw_at.y + dy + RH) % RH, (raw_at.x + dx + RW) % RW);
        response = std::clamp(sum, 0.0, 1.0);
    }
    return circular_peak(p.surface).shift_px;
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
        // estimate says. (phaseCorrelate windows p.a and p.b in place; the
        // next use of this size writes the patch again, and the zeros
        // around it stay zeros.)
        // The low-passed correlation where the whitened spectrum is mostly
        // noise (a faint patch) or blur (a large motion); elsewhere
        // cv::phaseCorrelate, whose whitened spectrum weighs a real scene's
        // fine texture as much as its smooth shading: with the low-pass on
        // every patch the ring's residuals on the shared real clips moved by
        // tenths of a pixel on frames with neither, and 19 of their 50
        // clip-method outputs got shakier, two of them shakier than the
        // input (docs/results.md, "Issue 12 at 931aa43").
        const bool low_pass = blurred || stddev[i] < options_.faint_stddev_grey;
        const cv::Point2d s = low_pass ? correlate(p, sigma, response)
                                       : cv::phaseCorrelate(p.a, p.b, p.window, &response);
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
