#include <gtest/gtest.h>

#include "estimators/gap_statistic.hpp"

using namespace disstab;

namespace {

cv::Mat blobs(const std::vector<cv::Point2f>& centres, int per_blob, float sigma,
              std::uint64_t seed) {
    cv::RNG rng(seed);
    cv::Mat data(int(centres.size()) * per_blob, 2, CV_32F);
    for (std::size_t c = 0; c < centres.size(); ++c)
        for (int i = 0; i < per_blob; ++i) {
            const int row = int(c) * per_blob + i;
            data.at<float>(row, 0) = centres[c].x + float(rng.gaussian(sigma));
            data.at<float>(row, 1) = centres[c].y + float(rng.gaussian(sigma));
        }
    return data;
}

}  // namespace

class GapStatisticPicksK : public ::testing::TestWithParam<GapReference> {};

TEST_P(GapStatisticPicksK, OnSyntheticClusters) {
    GapOptions options;
    options.reference = GetParam();
    options.max_clusters = 6;
    options.reference_sets = 10;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        options.seed = seed;
        EXPECT_EQ(choose_cluster_count(blobs({{0, 0}}, 150, 0.3f, seed), options).clusters, 1)
            << "seed " << seed;
        EXPECT_EQ(choose_cluster_count(blobs({{0, 0}, {4, 0}}, 100, 0.3f, seed), options).clusters,
                  2)
            << "seed " << seed;
        EXPECT_EQ(choose_cluster_count(blobs({{0, 0}, {4, 1}, {-1, 5}}, 80, 0.3f, seed), options)
                      .clusters,
                  3)
            << "seed " << seed;
        EXPECT_EQ(
            choose_cluster_count(blobs({{0, 0}, {5, 0}, {0, 5}, {5, 5}}, 60, 0.4f, seed), options)
                .clusters,
            4)
            << "seed " << seed;
    }
}

INSTANTIATE_TEST_SUITE_P(References, GapStatisticPicksK,
                         ::testing::Values(GapReference::BoundingBox, GapReference::PrincipalAxes));

TEST(GapStatistic, ElongatedSingleClusterIsOneWithPrincipalAxes) {
    // A single cluster stretched along a diagonal: the bounding-box reference
    // is mostly empty corners and may over-split; the PCA-aligned one does not.
    cv::RNG rng(3);
    cv::Mat data(200, 2, CV_32F);
    for (int i = 0; i < data.rows; ++i) {
        const float t = float(rng.gaussian(2.0)), u = float(rng.gaussian(0.2));
        data.at<float>(i, 0) = 0.707f * t - 0.707f * u;
        data.at<float>(i, 1) = 0.707f * t + 0.707f * u;
    }
    GapOptions options;
    options.reference = GapReference::PrincipalAxes;
    options.reference_sets = 10;
    EXPECT_EQ(choose_cluster_count(data, options).clusters, 1);
}

TEST(GapStatistic, IdenticalVectorsAreOneCluster) {
    cv::Mat data(100, 2, CV_32F, cv::Scalar(1.5f));
    EXPECT_EQ(choose_cluster_count(data, {}).clusters, 1);
}

TEST(GapStatistic, RespectsMinimum) {
    GapOptions options;
    options.min_clusters = 2;
    EXPECT_GE(choose_cluster_count(blobs({{0, 0}}, 100, 0.3f, 1), options).clusters, 2);
}

TEST(GapStatistic, Deterministic) {
    const cv::Mat data = blobs({{0, 0}, {3, 0}, {0, 3}}, 60, 0.6f, 11);
    GapOptions options;
    options.seed = 42;
    const GapResult a = choose_cluster_count(data, options);
    const GapResult b = choose_cluster_count(data, options);
    EXPECT_EQ(a.clusters, b.clusters);
    EXPECT_EQ(a.gap, b.gap);
}
