// src/frame/noise_level: Immerkaer's estimate against noise of known sigma.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "frame/noise_level.hpp"

using namespace disstab;

namespace {

cv::Mat with_noise(const cv::Mat& clean, double sigma, int seed) {
    cv::Mat noise(clean.size(), CV_32F), f32, out;
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
    clean.convertTo(f32, CV_32F);
    f32 += noise;
    f32.convertTo(out, CV_8U);
    return out;
}

}  // namespace

// White Gaussian noise on a flat grey frame: its sigma within 10% (the
// rounding to 8 bits adds 1/12 grey level^2 of its own).
TEST(NoiseLevel, RecoversTheSigmaOfWhiteNoise) {
    const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(128));
    for (double sigma : {1.0, 2.0, 4.0, 8.0}) {
        const double expected = std::sqrt(sigma * sigma + 1.0 / 12.0);
        EXPECT_NEAR(noise_sigma_grey(with_noise(flat, sigma, 7)), expected, 0.1 * expected)
            << "sigma " << sigma;
    }
}

// Smooth structure cancels: a flat frame and a plane ramp have none, and
// a ramp under noise does not raise it.
TEST(NoiseLevel, SmoothStructureIsNotNoise) {
    cv::Mat ramp(100, 150, CV_8UC1);
    for (int y = 0; y < ramp.rows; ++y)
        for (int x = 0; x < ramp.cols; ++x) ramp.at<uchar>(y, x) = uchar(x + y);  // up to 248
    EXPECT_LT(noise_sigma_grey(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0))), 1e-9);
    EXPECT_LT(noise_sigma_grey(ramp), 1e-9);
    EXPECT_NEAR(noise_sigma_grey(with_noise(ramp, 3.0, 3)), 3.0, 0.3);
}

TEST(NoiseLevel, TinyFramesHaveNone) {
    EXPECT_EQ(noise_sigma_grey(cv::Mat(2, 10, CV_8UC1, cv::Scalar(9))), 0.0);
}
