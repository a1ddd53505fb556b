// The number of clusters in a point set by the gap statistic: Tibshirani,
// Walther and Hastie, "Estimating the number of clusters in a data set via
// the gap statistic", J. R. Statist. Soc. B 63(2), 2001.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"

namespace disstab {

struct GapOptions {
    int min_clusters = 1;
    int max_clusters = 6;
    int reference_sets = 5;  ///< B
    GapReference reference = GapReference::PrincipalAxes;
    std::uint64_t seed = 1;
};

struct GapResult {
    int clusters = 1;         ///< the chosen k
    std::vector<double> gap;  ///< Gap(k) for k = 1 .. evaluated
    std::vector<double> s;    ///< s_k = sd_k sqrt(1 + 1/B)
};

/// Within-cluster dispersion W_k of `data` (N x 2, CV_32F) clustered by
/// K-means into k clusters: the pooled sum of squared distances to the
/// cluster means, Tibshirani et al. eq. (2). `labels` receives the labels.
double within_dispersion(const cv::Mat& data, int k, int attempts, cv::Mat& labels);

/// Choose k: the smallest k with Gap(k) >= Gap(k+1) - s_{k+1} (eq. 5 and the
/// rule of section 3), over k in [min_clusters, max_clusters].
GapResult choose_cluster_count(const cv::Mat& data, const GapOptions& options);

}  // namespace disstab
