// src/util/split_complex_dft: the 2-D transform against cv::dft on random
// complex images of the sizes cv::getOptimalDFTSize gives, the inverse, and
// the batched 1-D pass.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "util/split_complex_dft.hpp"

namespace disstab {
namespace {

// The largest difference, relative to the largest magnitude of the
// reference spectrum (float rounding of a transform of n samples grows
// with log n: 1e-5 holds to a few thousand samples with margin).
double relative_error(const cv::Mat& ref, SplitComplexDft2D& dft) {
    const int rows = ref.rows, cols = ref.cols;
    double peak = 0, err = 0;
    for (int y = 0; y < rows; ++y)
        for (int x = 0; x < cols; ++x) {
            const cv::Vec2f r = ref.at<cv::Vec2f>(y, x);
            const float re = dft.spectrum_re()[x * rows + y], im = dft.spectrum_im()[x * rows + y];
            peak = std::max(peak, double(std::hypot(r[0], r[1])));
            err = std::max(err, double(std::hypot(r[0] - re, r[1] - im)));
        }
    return err / peak;
}

TEST(SplitComplexDft2D, ForwardIsCvDft) {
    cv::RNG rng(14);
    // The ring's sizes at 640x480 (160 x 24, 24 x 96) and 1920x1080
    // (240 x 27, 27 x 108), and each radix alone.
    const cv::Size sizes[] = {{160, 24}, {24, 96}, {240, 27}, {27, 108}, {1, 1},   {2, 4},
                              {3, 5},    {16, 9},  {25, 8},   {45, 30},  {64, 50}, {81, 1}};
    for (const cv::Size size : sizes) {
        SCOPED_TRACE(testing::Message() << size);
        cv::Mat z(size, CV_32FC2);
        rng.fill(z, cv::RNG::UNIFORM, -100.0, 100.0);
        SplitComplexDft2D dft(size);
        for (int y = 0; y < size.height; ++y)
            for (int x = 0; x < size.width; ++x) {
                dft.image_re()[y * size.width + x] = z.at<cv::Vec2f>(y, x)[0];
                dft.image_im()[y * size.width + x] = z.at<cv::Vec2f>(y, x)[1];
            }
        cv::Mat ref;
        cv::dft(z, ref, cv::DFT_COMPLEX_OUTPUT);
        dft.forward();
        EXPECT_LT(relative_error(ref, dft), 1e-5);
        // And back: rows * cols times the image.
        dft.inverse();
        const double n = size.area();
        double err = 0;
        for (int y = 0; y < size.height; ++y)
            for (int x = 0; x < size.width; ++x) {
                const cv::Vec2f v = z.at<cv::Vec2f>(y, x);
                err = std::max(err, std::fabs(dft.image_re()[y * size.width + x] / n - v[0]));
                err = std::max(err, std::fabs(dft.image_im()[y * size.width + x] / n - v[1]));
            }
        EXPECT_LT(err, 1e-3);  // of values up to 100
    }
}

TEST(SplitComplexDft2D, BatchedPassTransformsEverySequence) {
    // Three sequences of length 60 side by side: each its own cv::dft.
    const int n = 60, batch = 3;
    cv::RNG rng(3);
    std::vector<float> re(n * batch), im(n * batch), tr(n * batch), ti(n * batch);
    for (auto& v : re) v = rng.uniform(-1.f, 1.f);
    for (auto& v : im) v = rng.uniform(-1.f, 1.f);
    std::vector<cv::Mat> refs;
    for (int b = 0; b < batch; ++b) {
        cv::Mat seq(1, n, CV_32FC2), out;
        for (int j = 0; j < n; ++j)
            seq.at<cv::Vec2f>(0, j) = {re[j * batch + b], im[j * batch + b]};
        cv::dft(seq, out, cv::DFT_COMPLEX_OUTPUT | cv::DFT_ROWS);
        refs.push_back(out);
    }
    const auto plan = SplitComplexDft2D::plan(n);
    SplitComplexDft2D::transform_batched(plan, batch, re.data(), im.data(), tr.data(), ti.data());
    for (int b = 0; b < batch; ++b)
        for (int j = 0; j < n; ++j) {
            EXPECT_NEAR(re[j * batch + b], refs[b].at<cv::Vec2f>(0, j)[0], 1e-4);
            EXPECT_NEAR(im[j * batch + b], refs[b].at<cv::Vec2f>(0, j)[1], 1e-4);
        }
}

// How the border ring uses it (src/trust/border_probe.cpp): two real
// images a and b as one complex image a + i b; each one's spectrum is then
// A = (Z + Z') / 2 and B = (Z - Z') / 2i, Z' = conj(Z(-k)).
TEST(SplitComplexDft2D, TwoRealImagesInOneTransform) {
    cv::RNG rng(12);
    for (const cv::Size size : {cv::Size(160, 24), cv::Size(27, 108)}) {
        SCOPED_TRACE(testing::Message() << size);
        cv::Mat a(size, CV_32F), b(size, CV_32F), fa, fb;
        rng.fill(a, cv::RNG::UNIFORM, -50.0, 50.0);
        rng.fill(b, cv::RNG::UNIFORM, -50.0, 50.0);
        cv::dft(a, fa, cv::DFT_COMPLEX_OUTPUT);
        cv::dft(b, fb, cv::DFT_COMPLEX_OUTPUT);
        SplitComplexDft2D dft(size);
        const int M = size.height, N = size.width;
        for (int y = 0; y < M; ++y)
            for (int x = 0; x < N; ++x) {
                dft.image_re()[y * N + x] = a.at<float>(y, x);
                dft.image_im()[y * N + x] = b.at<float>(y, x);
            }
        dft.forward();
        double peak = 0, err = 0;
        for (int ky = 0; ky < M; ++ky)
            for (int kx = 0; kx < N; ++kx) {
                const int i = kx * M + ky, j = ((N - kx) % N) * M + (M - ky) % M;
                const float zr = dft.spectrum_re()[i], zi = dft.spectrum_im()[i];
                const float mr = dft.spectrum_re()[j], mi = dft.spectrum_im()[j];
                const cv::Vec2f ea = fa.at<cv::Vec2f>(ky, kx), eb = fb.at<cv::Vec2f>(ky, kx);
                peak = std::max(
                    {peak, double(std::hypot(ea[0], ea[1])), double(std::hypot(eb[0], eb[1]))});
                err = std::max(
                    {err, double(std::hypot(0.5f * (zr + mr) - ea[0], 0.5f * (zi - mi) - ea[1])),
                     double(std::hypot(0.5f * (zi + mi) - eb[0], 0.5f * (mr - zr) - eb[1]))});
            }
        EXPECT_LT(err / peak, 1e-5);
    }
}

TEST(SplitComplexDft2D, RefusesOtherPrimes) {
    EXPECT_THROW(SplitComplexDft2D::plan(14), cv::Exception);
}

}  // namespace
}  // namespace disstab
