// K-means of 2-D points, the same computation as cv::kmeans with
// KMEANS_PP_CENTERS (Arthur and Vassilvitskii, "k-means++: the advantages of
// careful seeding", SODA 2007, with 3 seeding trials), specialised for two
// dimensions.
#pragma once

#include <opencv2/core.hpp>

namespace disstab {

/// cv::kmeans(data, k, labels, TermCriteria(EPS | COUNT, max_iterations,
/// epsilon), attempts, KMEANS_PP_CENTERS) for `data` N x 2 CV_32F
/// (continuous), k >= 2, k <= N: the same compactness and labels, bit for
/// bit, drawing the same numbers from cv::theRNG(). cv::kmeans handles any
/// dimension through a distance function call and a parallel loop per pass;
/// on the gap statistic's 2-D vectors (a few hundred per call, ~40 calls a
/// frame) that overhead was 80% of its cost.
double kmeans_2d(const cv::Mat& data, int k, int attempts, int max_iterations, double epsilon,
                 cv::Mat& labels);

}  // namespace disstab
