// src/flow/sparse_dis_flow: DIS's inverse search with the flow computed at
// given points only. Ground truth: known shifts and rotations of a textured
// frame (cv::warpAffine, so curr(M p) = prev(p) and the flow at p is
// M p - p); and the same flow as cv::DISOpticalFlow with the settings it
// mirrors, at the same points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "flow/sparse_dis_flow.hpp"

using namespace disstab;

namespace {

// Blurred noise at two scales: texture in every direction, like the
// synthetic scenes, without their structure.
cv::Mat texture(cv::Size size, int seed) {
    cv::Mat fine(size, CV_32F), coarse(size, CV_32F);
    cv::RNG rng(seed);
    rng.fill(fine, cv::RNG::UNIFORM, 0, 255);
    rng.fill(coarse, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.5);
    cv::GaussianBlur(coarse, coarse, cv::Size(0, 0), 6.0);
    cv::Mat sum = 0.6 * fine + 0.4 * coarse, out;
    cv::normalize(sum, sum, 20, 235, cv::NORM_MINMAX);
    sum.convertTo(out, CV_8U);
    return out;
}

std::vector<cv::Point> grid(cv::Size size, int step, int border) {
    std::vector<cv::Point> points;
    for (int y = border; y < size.height - border; y += step)
        for (int x = border; x < size.width - border; x += step) points.emplace_back(x, y);
    return points;
}

// Translation (tx, ty) px and rotation angle_deg about the frame's centre.
cv::Matx23d rigid(cv::Size size, double tx, double ty, double angle_deg) {
    cv::Mat m =
        cv::getRotationMatrix2D(cv::Point2f(size.width / 2.0f, size.height / 2.0f), angle_deg, 1.0);
    m.at<double>(0, 2) += tx;
    m.at<double>(1, 2) += ty;
    return cv::Matx23d(m);
}

struct ErrorStats {
    double median = 0, p95 = 0;
    int finite = 0;
};

ErrorStats errors_against(const std::vector<cv::Point>& points,
                          const std::vector<cv::Point2f>& flows, const cv::Matx23d& m) {
    std::vector<double> e;
    ErrorStats s;
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!std::isfinite(flows[i].x) || !std::isfinite(flows[i].y)) continue;
        ++s.finite;
        const cv::Point2d p(points[i]);
        const cv::Point2d q(m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2),
                            m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2));
        e.push_back(std::hypot(flows[i].x - (q.x - p.x), flows[i].y - (q.y - p.y)));
    }
    if (e.empty()) return s;
    std::sort(e.begin(), e.end());
    s.median = e[e.size() / 2];
    s.p95 = e[std::min(e.size() - 1, e.size() * 95 / 100)];
    return s;
}

}  // namespace

// Shifts and rotations within what consecutive shaky frames do (the
// accuracy sequences: jitter 5 px, 0.8 deg RMS), at the analysis size of a
// 640x480 stream: the flow at the grid points is the motion's to a tenth of
// a pixel at the median and a fifth at the 95th percentile (measured: 0.03-
// 0.07 px and 0.07-0.14 px).
TEST(SparseDisFlow, KnownRigidMotions) {
    const cv::Size size(320, 240);
    const cv::Mat prev = texture(size, 3);
    const auto points = grid(size, 8, 16);
    struct Case {
        double tx, ty, deg;
    };
    for (const Case c : {Case{3.4, -2.2, 0.0}, Case{-7.6, 5.3, 0.0}, Case{1.2, 0.8, 1.0},
                         Case{-4.5, -3.1, -1.5}, Case{0.0, 0.0, 0.0}}) {
        const cv::Matx23d m = rigid(size, c.tx, c.ty, c.deg);
        cv::Mat curr;
        cv::warpAffine(prev, curr, m, size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
        SparseDisFlow flow;
        std::vector<cv::Point2f> flows;
        flow.calc(prev, curr, points, flows);
        ASSERT_EQ(flows.size(), points.size());
        const ErrorStats s = errors_against(points, flows, m);
        SCOPED_TRACE(cv::format("motion (%.1f, %.1f) px, %.1f deg", c.tx, c.ty, c.deg));
        EXPECT_EQ(s.finite, int(points.size()));
        EXPECT_LT(s.median, 0.1);
        EXPECT_LT(s.p95, 0.2);
    }
}

// It is DIS's flow, not another one: against cv::DISOpticalFlow with the
// settings it mirrors (ultrafast preset, finest level 1), read at the same
// points, over a shaky sequence (so with the previous pair's flow as
// temporal candidates in both), bit for bit. The kmeans estimator reacts
// visibly to differences of a thousandth of a pixel on real footage
// (docs/performance.md), so close is not enough for kmeans-flow=dis-sparse
// to stand in for dis-fine; this holds for the OpenCV build it is tested
// with (its four-lane sums in the patch cost, its resize arithmetic).
TEST(SparseDisFlow, AgreesWithOpenCVsDenseDis) {
    const cv::Size size(320, 240);
    const cv::Mat base = texture(size, 11);
    const auto points = grid(size, 8, 8);
    cv::Ptr<cv::DISOpticalFlow> dis =
        cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_ULTRAFAST);
    dis->setFinestScale(1);
    SparseDisFlow sparse;
    cv::Mat dense;
    std::vector<cv::Point2f> flows;
    cv::Mat prev;
    cv::warpAffine(base, prev, rigid(size, 0, 0, 0), size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    const double shakes[][3] = {
        {2.5, -1.5, 0.3}, {-3.0, 2.0, -0.5}, {4.2, 0.7, 0.2}, {-1.1, -3.6, 0.6}};
    double pose_x = 0, pose_y = 0, pose_deg = 0;
    for (const auto& s : shakes) {
        pose_x += s[0];
        pose_y += s[1];
        pose_deg += s[2];
        cv::Mat curr;
        cv::warpAffine(base, curr, rigid(size, pose_x, pose_y, pose_deg), size, cv::INTER_LINEAR,
                       cv::BORDER_REFLECT);
        dis->calc(prev, curr, dense);
        sparse.calc(prev, curr, points, flows);
        int different = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            const cv::Point2f f = dense.at<cv::Point2f>(points[i]);
            if (flows[i].x != f.x || flows[i].y != f.y) ++different;
        }
        EXPECT_EQ(different, 0);
        prev = curr;
    }
}

// The pyramid of the previous pair's curr is reused when it is this pair's
// prev; without temporal candidates the result must then be the one a new
// instance computes for the same pair.
TEST(SparseDisFlow, ReusedPyramidGivesTheSameFlow) {
    const cv::Size size(320, 240);
    const cv::Mat a = texture(size, 5);
    cv::Mat b, c;
    cv::warpAffine(a, b, rigid(size, 2.0, 1.0, 0.3), size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::warpAffine(a, c, rigid(size, -1.0, 3.0, -0.4), size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    SparseDisOptions o;
    o.temporal_candidates = false;
    const auto points = grid(size, 8, 8);
    SparseDisFlow streamed(o), fresh(o);
    std::vector<cv::Point2f> f1, f2;
    streamed.calc(a, b, points, f1);
    streamed.calc(b.clone(), c, points, f1);
    fresh.calc(b, c, points, f2);
    for (std::size_t i = 0; i < points.size(); ++i) {
        EXPECT_EQ(f1[i].x, f2[i].x);
        EXPECT_EQ(f1[i].y, f2[i].y);
    }
}

// Frames too small for a patch at the finest level give no flow (NaN), and
// other sizes after that work (a new size forgets the old pair).
TEST(SparseDisFlow, TinyFramesGiveNoFlowAndSizesCanChange) {
    SparseDisFlow flow;
    std::vector<cv::Point2f> flows;
    const cv::Mat tiny = texture(cv::Size(12, 10), 1);
    flow.calc(tiny, tiny, {cv::Point(5, 5)}, flows);
    ASSERT_EQ(flows.size(), 1u);
    EXPECT_FALSE(std::isfinite(flows[0].x));
    for (const cv::Size size : {cv::Size(320, 240), cv::Size(480, 270), cv::Size(96, 64)}) {
        const cv::Mat prev = texture(size, 2);
        const cv::Matx23d m = rigid(size, 1.5, -0.5, 0.0);
        cv::Mat curr;
        cv::warpAffine(prev, curr, m, size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
        const auto points = grid(size, 8, 16);
        flow.calc(prev, curr, points, flows);
        const ErrorStats s = errors_against(points, flows, m);
        SCOPED_TRACE(cv::format("%dx%d", size.width, size.height));
        EXPECT_EQ(s.finite, int(points.size()));
        EXPECT_LT(s.median, 0.1);
    }
}
