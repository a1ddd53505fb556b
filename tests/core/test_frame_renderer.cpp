// FrameRenderer per border kind, on pixels: black is the plane's black,
// replicate / reflect copy the edge the way OpenCV defines it and leave no
// black, fill-previous takes the uncovered pixels from the previous output.
#include <gtest/gtest.h>

#include <vector>

#include <opencv2/imgproc.hpp>

#include "disstab/stabilizer.hpp"
#include "synthetic/synthetic_scene.hpp"
#include "warp/affine_compensator.hpp"
#include "warp/frame_renderer.hpp"

using namespace disstab;

namespace {

const cv::Size kSize(96, 64);

// Values 40..200 only, so no pixel of the input is black (0, 16 or 128).
cv::Mat texture(cv::Size size, std::uint64_t seed) {
    cv::Mat t = synth::textured_image(size, seed), out;
    t.convertTo(out, CV_8U, 160.0 / 255.0, 40.0);
    return out;
}

FrameResult result_with(const RigidTransform& correction, const RigidTransform& raw_path = {},
                        bool analysed = true) {
    FrameResult r;
    r.size = kSize;
    r.analysed = analysed;
    r.correction = correction;
    r.raw_path = raw_path;
    return r;
}

// I420-like: full-size Y, 2x2-subsampled U and V.
struct Frame {
    std::vector<cv::Mat> planes;
};

Frame i420(std::uint64_t seed) {
    Frame f;
    f.planes.push_back(texture(kSize, seed));
    f.planes.push_back(texture({kSize.width / 2, kSize.height / 2}, seed + 100));
    f.planes.push_back(texture({kSize.width / 2, kSize.height / 2}, seed + 200));
    return f;
}

const std::vector<PlaneFormat>& i420_formats() {
    static const std::vector<PlaneFormat> f = {
        {{1, 1}, cv::Scalar(16)}, {{2, 2}, cv::Scalar(128)}, {{2, 2}, cv::Scalar(128)}};
    return f;
}

std::vector<cv::Mat> blank_like(const std::vector<cv::Mat>& in) {
    std::vector<cv::Mat> out;
    for (const cv::Mat& m : in) out.emplace_back(m.size(), m.type(), cv::Scalar(1));
    return out;
}

std::vector<cv::Mat> render(FrameRenderer& r, BorderKind kind, const FrameResult& result,
                            const std::vector<cv::Mat>& in,
                            const std::vector<PlaneFormat>& formats) {
    std::vector<cv::Mat> out = blank_like(in);
    r.render(AffineCompensator(), kind, result, in, out, kSize, formats);
    return out;
}

int count_value(const cv::Mat& m, int v) {
    cv::Mat eq = m == v;
    return cv::countNonZero(eq);
}

}  // namespace

TEST(FrameRenderer, EdgeModeOfEachBorder) {
    EXPECT_EQ(edge_mode(BorderKind::Black), EdgeMode::Constant);
    EXPECT_EQ(edge_mode(BorderKind::Replicate), EdgeMode::Replicate);
    EXPECT_EQ(edge_mode(BorderKind::Reflect), EdgeMode::Reflect);
    EXPECT_EQ(edge_mode(BorderKind::Crop), EdgeMode::Constant);
    EXPECT_EQ(edge_mode(BorderKind::AdaptiveZoom), EdgeMode::Constant);
    EXPECT_EQ(edge_mode(BorderKind::FillPrevious), EdgeMode::Constant);
}

TEST(FrameRenderer, BlackFillsEachPlaneWithItsBlack) {
    const Frame f = i420(1);
    FrameRenderer r;
    // 8 px right, 6 px up: columns 0..7 and rows 58..63 have no source.
    const auto out =
        render(r, BorderKind::Black, result_with({8, -6, 0}), f.planes, i420_formats());
    const cv::Mat& y = out[0];
    EXPECT_EQ(count_value(y(cv::Rect(0, 0, 8, 64)), 16), 8 * 64);
    EXPECT_EQ(count_value(y(cv::Rect(0, 58, 96, 6)), 16), 96 * 6);
    EXPECT_EQ(count_value(y, 16), 8 * 64 + 88 * 6) << "only the uncovered pixels are black";
    for (int p : {1, 2}) {
        EXPECT_EQ(count_value(out[p](cv::Rect(0, 0, 4, 32)), 128), 4 * 32);
        EXPECT_EQ(count_value(out[p](cv::Rect(0, 29, 48, 3)), 128), 48 * 3);
        // the rest is the input plane moved by (4, -3)
        EXPECT_EQ(cv::norm(out[p](cv::Rect(4, 0, 44, 29)), f.planes[p](cv::Rect(0, 3, 44, 29)),
                           cv::NORM_INF),
                  0.0);
    }
    // the covered part is the input, moved
    EXPECT_EQ(y.at<uchar>(10, 20), f.planes[0].at<uchar>(16, 12));
}

TEST(FrameRenderer, ReplicateCopiesTheEdgePixel) {
    const Frame f = i420(2);
    FrameRenderer r;
    const auto out =
        render(r, BorderKind::Replicate, result_with({8, 0, 0}), f.planes, i420_formats());
    for (int row = 0; row < kSize.height; ++row)
        for (int x = 0; x < 8; ++x)
            ASSERT_EQ(out[0].at<uchar>(row, x), f.planes[0].at<uchar>(row, 0)) << row << "," << x;
    for (int row = 0; row < kSize.height / 2; ++row)
        for (int x = 0; x < 4; ++x)
            ASSERT_EQ(out[1].at<uchar>(row, x), f.planes[1].at<uchar>(row, 0)) << row << "," << x;
}

TEST(FrameRenderer, ReflectMirrorsAboutTheEdgePixel) {
    const Frame f = i420(3);
    FrameRenderer r;
    // down by 6: output row y < 6 shows input row 6 - y (BORDER_REFLECT_101)
    const auto out =
        render(r, BorderKind::Reflect, result_with({0, 6, 0}), f.planes, i420_formats());
    for (int y = 0; y < 6; ++y)
        for (int x = 0; x < kSize.width; ++x)
            ASSERT_EQ(out[0].at<uchar>(y, x), f.planes[0].at<uchar>(6 - y, x)) << y << "," << x;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < kSize.width / 2; ++x)
            ASSERT_EQ(out[2].at<uchar>(y, x), f.planes[2].at<uchar>(3 - y, x)) << y << "," << x;
}

TEST(FrameRenderer, ReplicateAndReflectLeaveNoBlackUnderRotation) {
    const Frame f = i420(4);
    const RigidTransform c{5.3, -4.7, rad_from_deg(3.0)};
    for (BorderKind k : {BorderKind::Replicate, BorderKind::Reflect}) {
        FrameRenderer r;
        const auto out = render(r, k, result_with(c), f.planes, i420_formats());
        double lo = 0;
        cv::minMaxLoc(out[0], &lo);
        EXPECT_GE(lo, 40.0) << int(k);
        cv::minMaxLoc(out[1], &lo);
        EXPECT_GE(lo, 40.0) << int(k);
    }
    // the same correction with black does leave black
    FrameRenderer r;
    const auto out = render(r, BorderKind::Black, result_with(c), f.planes, i420_formats());
    EXPECT_GT(count_value(out[0], 16), 300);
}

// The first output has nothing before it: its uncovered pixels are black.
TEST(FrameRenderer, FillPreviousWithoutAPreviousFrameIsBlack) {
    const Frame f = i420(5);
    FrameRenderer r;
    const auto out =
        render(r, BorderKind::FillPrevious, result_with({6, 0, 0}), f.planes, i420_formats());
    EXPECT_EQ(count_value(out[0](cv::Rect(0, 0, 6, 64)), 16), 6 * 64);
}

// A still view (the correction undoes the camera's move exactly): the
// uncovered pixels are the previous output's, at the same place.
TEST(FrameRenderer, FillPreviousTakesThePreviousOutputPixels) {
    const Frame a = i420(6), b = i420(7);
    FrameRenderer r;
    const auto first =
        render(r, BorderKind::FillPrevious, result_with({}), a.planes, i420_formats());
    // camera moved: content 10 px left; the correction puts it back
    const auto second = render(r, BorderKind::FillPrevious, result_with({10, 0, 0}, {-10, 0, 0}),
                               b.planes, i420_formats());
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < 10; ++x)
            ASSERT_EQ(second[0].at<uchar>(y, x), first[0].at<uchar>(y, x)) << y << "," << x;
    for (int y = 0; y < kSize.height / 2; ++y)
        for (int x = 0; x < 5; ++x)
            ASSERT_EQ(second[1].at<uchar>(y, x), first[1].at<uchar>(y, x)) << y << "," << x;
    // the covered part is this frame's
    EXPECT_EQ(second[0].at<uchar>(20, 50), b.planes[0].at<uchar>(20, 40));
    EXPECT_EQ(count_value(second[0], 16), 0);
}

// A panning view: the previous output is moved by the change of the view,
// so static content lines up. View V = correction o raw path.
TEST(FrameRenderer, FillPreviousFollowsTheChangeOfTheView) {
    const Frame a = i420(8), b = i420(9);
    FrameRenderer r;
    const auto first =
        render(r, BorderKind::FillPrevious, result_with({}), a.planes, i420_formats());
    // content moved 10 px left, the correction brings back 6: the view
    // moved 4 px left, so previous-output pixel x + 4 appears at x
    const auto second = render(r, BorderKind::FillPrevious, result_with({6, 0, 0}, {-10, 0, 0}),
                               b.planes, i420_formats());
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < 6; ++x)
            ASSERT_EQ(second[0].at<uchar>(y, x), first[0].at<uchar>(y, x + 4)) << y << "," << x;
}

// A fractional correction: the pixels at the edge of the covered area are
// not blended with black (no dark seam between frame and mosaic). Flat
// frames: every output pixel is either this frame's value or the previous
// output's, nothing in between or darker.
TEST(FrameRenderer, FillPreviousLeavesNoDarkSeam) {
    const std::vector<cv::Mat> a = {cv::Mat(kSize, CV_8UC1, cv::Scalar(120)),
                                    cv::Mat(kSize / 2, CV_8UC1, cv::Scalar(90)),
                                    cv::Mat(kSize / 2, CV_8UC1, cv::Scalar(170))};
    const std::vector<cv::Mat> b = {cv::Mat(kSize, CV_8UC1, cv::Scalar(100)),
                                    cv::Mat(kSize / 2, CV_8UC1, cv::Scalar(60)),
                                    cv::Mat(kSize / 2, CV_8UC1, cv::Scalar(200))};
    for (const RigidTransform& c :
         {RigidTransform{5.4, -3.6, rad_from_deg(0.7)}, RigidTransform{-5.4, 3.6, 0},
          RigidTransform{-5.6, -3.3, rad_from_deg(-0.4)}}) {
        FrameRenderer r;
        render(r, BorderKind::FillPrevious, result_with({}), a, i420_formats());
        const auto second =
            render(r, BorderKind::FillPrevious, result_with(c, inverse(c)), b, i420_formats());
        for (std::size_t p = 0; p < second.size(); ++p) {
            const int mine = int(b[p].at<uchar>(0, 0)), previous = int(a[p].at<uchar>(0, 0));
            const int n = count_value(second[p], mine) + count_value(second[p], previous);
            EXPECT_EQ(n, int(second[p].total()))
                << "plane " << p << " correction " << c.dx_px << "," << c.dy_px << ": "
                << int(second[p].total()) - n << " blended pixels";
            EXPECT_GT(count_value(second[p], previous), 0);
        }
    }
}

// A restarted path (not analysed) drops the previous output.
TEST(FrameRenderer, FillPreviousForgetsAcrossARestart) {
    const Frame a = i420(12), b = i420(13);
    FrameRenderer r;
    render(r, BorderKind::FillPrevious, result_with({}), a.planes, i420_formats());
    const auto second =
        render(r, BorderKind::FillPrevious, result_with({10, 0, 0}, {-10, 0, 0}, false), b.planes,
               i420_formats());
    EXPECT_EQ(count_value(second[0](cv::Rect(0, 0, 10, 64)), 16), 10 * 64);
    // and so does reset()
    FrameRenderer s;
    render(s, BorderKind::FillPrevious, result_with({}), a.planes, i420_formats());
    s.reset();
    const auto third = render(s, BorderKind::FillPrevious, result_with({10, 0, 0}, {-10, 0, 0}),
                              b.planes, i420_formats());
    EXPECT_EQ(count_value(third[0](cv::Rect(0, 0, 10, 64)), 16), 10 * 64);
}

TEST(FrameRenderer, RejectsMismatchedPlaneLists) {
    const Frame a = i420(14);
    FrameRenderer r;
    std::vector<cv::Mat> out = blank_like(a.planes);
    std::vector<PlaneFormat> two(i420_formats().begin(), i420_formats().begin() + 2);
    EXPECT_THROW(r.render(AffineCompensator(), BorderKind::Black, result_with({}), a.planes, out,
                          kSize, two),
                 std::invalid_argument);
}
