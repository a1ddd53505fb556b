// Complex 2-D discrete Fourier transforms of one small size, in float, on
// split real and imaginary planes: the border ring's phase correlations
// (src/trust/border_probe.cpp) transform patches of 160 x 24 and 24 x 96
// samples (at 640x480), where cv::dft spends 87-97 instructions a sample
// and was a fifth of the default's instructions per frame
// (docs/performance.md, issue 14).
//
// A mixed-radix (2, 3, 4, 5) Stockham autosort FFT (Cooley & Tukey 1965;
// Stockham's self-sorting form, Cochran et al. 1967, as in Van Loan,
// "Computational Frameworks for the Fast Fourier Transform", 1992), done on
// many sequences at once: a pass along the rows transforms every column in
// the same loop, sample by sample, so each butterfly's inner loop runs over
// contiguous floats, which the compiler vectorises (AVX2 where the CPU has
// it). The other pass works on the transposed plane the same way.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace disstab {

class SplitComplexDft2D {
public:
    /// rows and cols: products of 2, 3 and 5 (what cv::getOptimalDFTSize
    /// returns), each at least 1.
    explicit SplitComplexDft2D(cv::Size size);

    cv::Size size() const { return size_; }

    /// The image: row-major, rows x cols, real and imaginary planes.
    /// forward() reads it (and leaves it undefined); inverse() writes it.
    float* image_re() { return image_re_.data(); }
    float* image_im() { return image_im_.data(); }
    /// The spectrum, transposed: the bin of vertical frequency ky and
    /// horizontal frequency kx at [kx * rows + ky]. forward() writes it;
    /// inverse() reads it (and leaves it undefined).
    float* spectrum_re() { return spectrum_re_.data(); }
    float* spectrum_im() { return spectrum_im_.data(); }

    /// F(ky, kx) = sum f(y, x) exp(-2 pi i (ky y / rows + kx x / cols)),
    /// as cv::dft of the complex image (to float rounding).
    void forward();
    /// f(y, x) = sum F(ky, kx) exp(+2 pi i (...)), unscaled (cv::idft
    /// without DFT_SCALE): forward() then inverse() is rows * cols times
    /// the image.
    void inverse();

    /// One pass of the batched 1-D transform, in place on (re, im) with
    /// (tmp_re, tmp_im) as scratch: `batch` sequences of length `n`,
    /// sample j of sequence b at [j * batch + b]. Public for the tests.
    struct Plan1D {
        int n = 1;
        std::vector<int> radices;
        /// per stage: for each output group q < m and t in 1..p-1, the
        /// twiddle exp(-2 pi i q t / n_stage), real and imaginary
        std::vector<std::vector<float>> twiddle_re, twiddle_im;
    };
    static Plan1D plan(int n);
    /// Forward direction; the inverse is the forward transform with the
    /// real and imaginary planes exchanged (on input and output).
    static void transform_batched(const Plan1D& plan, int batch, float* re, float* im,
                                  float* tmp_re, float* tmp_im);

private:
    cv::Size size_;
    Plan1D along_rows_;  ///< length rows: transforms the columns
    Plan1D along_cols_;  ///< length cols: transforms the rows
    std::vector<float> image_re_, image_im_, spectrum_re_, spectrum_im_, tmp_re_, tmp_im_;
};

}  // namespace disstab
