// src/estimators/corner_detection: the structure tensor, local maxima and
// distance thinning shared by method=harris and method=anisotropy.
#include <gtest/gtest.h>

#include <vector>

#include <opencv2/core.hpp>

#include "estimators/corner_detection.hpp"

using namespace disstab;

// Constant gradients: the tensor is their products wherever the window
// lies inside the image, whatever the window.
TEST(CornerDetection, StructureTensorOfConstantGradients) {
    const cv::Mat gx(40, 50, CV_32F, cv::Scalar(3.0f)), gy(40, 50, CV_32F, cv::Scalar(-2.0f));
    for (const TensorWindow window : {TensorWindow{TensorWindow::Kind::Gaussian, 1.5},
                                      TensorWindow{TensorWindow::Kind::Box, 7}}) {
        StructureTensor t;
        structure_tensor(gx, gy, window, t);
        ASSERT_EQ(t.jxx.size(), gx.size());
        EXPECT_FLOAT_EQ(t.jxx.at<float>(20, 25), 9.0f);
        EXPECT_FLOAT_EQ(t.jyy.at<float>(20, 25), 4.0f);
        EXPECT_FLOAT_EQ(t.jxy.at<float>(20, 25), -6.0f);
    }
}

// Peaks of known height: the local maxima above the floor and off the
// border, strongest first, equal ones in raster order.
TEST(CornerDetection, LocalMaximaStrongestFirstTiesInRasterOrder) {
    cv::Mat response(60, 80, CV_32F, cv::Scalar(0.0f));
    response.at<float>(30, 40) = 9;
    response.at<float>(31, 41) = 5;  // next to a stronger one: not a maximum
    response.at<float>(10, 60) = 7;
    response.at<float>(10, 20) = 7;  // ties the one above, earlier in its row
    response.at<float>(50, 10) = 2;  // below the floor
    response.at<float>(1, 1) = 20;   // within the border
    cv::Mat dilated;
    std::vector<CornerCandidate> found;
    local_maxima(response, 3, 3.0f, dilated, found);
    ASSERT_EQ(found.size(), 3u);
    EXPECT_EQ(found[0].position, cv::Point(40, 30));
    EXPECT_EQ(found[0].response, 9.0f);
    EXPECT_EQ(found[1].position, cv::Point(20, 10));
    EXPECT_EQ(found[2].position, cv::Point(60, 10));
}

// Greedy thinning keeps the order, drops what is too close to a kept
// corner (even in a neighbouring grid cell), and stops at max_corners.
TEST(CornerDetection, ThinningKeepsTheStrongestApart) {
    const std::vector<CornerCandidate> candidates = {{9, {50, 50}}, {8, {55, 52}}, {7, {59, 50}},
                                                     {6, {61, 50}}, {5, {10, 10}}, {4, {90, 90}}};
    std::vector<cv::Point> kept;
    thin_by_distance(candidates, {100, 100}, 10, 10, kept);
    // (55, 52) is 5.4 px from (50, 50); (59, 50) is 9 px away; (61, 50) 11 px.
    EXPECT_EQ(kept, (std::vector<cv::Point>{{50, 50}, {61, 50}, {10, 10}, {90, 90}}));
    thin_by_distance(candidates, {100, 100}, 10, 2, kept);
    EXPECT_EQ(kept, (std::vector<cv::Point>{{50, 50}, {61, 50}}));
    // Minimum distance 1: nothing is too close.
    thin_by_distance(candidates, {100, 100}, 0, 10, kept);
    EXPECT_EQ(kept.size(), candidates.size());
}
