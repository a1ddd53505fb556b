// kmeans_2d must be cv::kmeans (KMEANS_PP_CENTERS) bit for bit: the gap
// statistic and the kmeans estimator's clusters depend on every label.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "estimators/kmeans_2d.hpp"

using namespace disstab;

namespace {

// Points in a few blobs of random spread, some duplicated, some outliers:
// the flow vectors the estimator clusters look like this.
cv::Mat sample_points(int n, int blobs, cv::RNG& rng) {
    cv::Mat data(n, 2, CV_32F);
    std::vector<cv::Point2f> centres;
    for (int b = 0; b < blobs; ++b)
        centres.emplace_back(float(rng.uniform(-20.0, 20.0)), float(rng.uniform(-20.0, 20.0)));
    const double sigma = rng.uniform(0.01, 3.0);
    for (int i = 0; i < n; ++i) {
        const cv::Point2f c = centres[std::size_t(rng.uniform(0, blobs))];
        if (i > 0 && rng.uniform(0, 10) == 0) {
            data.row(i - 1).copyTo(data.row(i));  // exact duplicates
        } else if (rng.uniform(0, 20) == 0) {
            data.at<float>(i, 0) = float(rng.uniform(-100.0, 100.0));
            data.at<float>(i, 1) = float(rng.uniform(-100.0, 100.0));
        } else {
            data.at<float>(i, 0) = c.x + float(rng.gaussian(sigma));
            data.at<float>(i, 1) = c.y + float(rng.gaussian(sigma));
        }
    }
    return data;
}

}  // namespace

TEST(KMeans2D, SameAsOpenCvBitForBit) {
    cv::RNG gen(12345);
    int cases = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        const int n = gen.uniform(4, 1200);
        const int k = gen.uniform(2, std::min(n, 8) + 1);
        const int attempts = gen.uniform(1, 4);
        const cv::Mat data = sample_points(n, gen.uniform(1, 7), gen);
        const std::uint64_t seed = gen.next();

        cv::theRNG().state = seed;
        cv::Mat want_labels, centres;
        const double want =
            cv::kmeans(data, k, want_labels,
                       cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 20, 1e-3),
                       attempts, cv::KMEANS_PP_CENTERS, centres);
        const std::uint64_t want_state = cv::theRNG().state;

        cv::theRNG().state = seed;
        cv::Mat got_labels;
        const double got = kmeans_2d(data, k, attempts, 20, 1e-3, got_labels);
        ASSERT_EQ(got, want) << "trial " << trial << " n " << n << " k " << k << " attempts "
                             << attempts;
        ASSERT_EQ(cv::theRNG().state, want_state);
        ASSERT_EQ(got_labels.size(), want_labels.size());
        ASSERT_EQ(cv::countNonZero(got_labels != want_labels), 0) << "n " << n << " k " << k;
        ++cases;
    }
    EXPECT_EQ(cases, 2000);
}

TEST(KMeans2D, SeparatesTwoBlobs) {
    cv::Mat data(40, 2, CV_32F);
    for (int i = 0; i < 40; ++i) {
        data.at<float>(i, 0) = i < 20 ? -5.f + 0.01f * i : 5.f - 0.01f * i;
        data.at<float>(i, 1) = 0.f;
    }
    cv::Mat labels;
    cv::theRNG().state = 7;
    kmeans_2d(data, 2, 2, 20, 1e-3, labels);
    for (int i = 1; i < 20; ++i) EXPECT_EQ(labels.at<int>(i), labels.at<int>(0));
    for (int i = 21; i < 40; ++i) EXPECT_EQ(labels.at<int>(i), labels.at<int>(20));
    EXPECT_NE(labels.at<int>(0), labels.at<int>(20));
}
