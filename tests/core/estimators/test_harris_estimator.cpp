// method=harris: what only the Harris tracker does (its ground-truth cases
// and what every method does alike: test_estimators.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "disstab/stabilizer.hpp"
#include "estimator_cases.hpp"
#include "estimators/harris_estimator.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;
using namespace disstab::test;

// A faint ramp is not texture.
TEST(Harris, AFaintRampGivesNoEstimate) {
    HarrisEstimator est({});
    cv::Mat ramp(240, 320, CV_8UC1);
    for (int y = 0; y < ramp.rows; ++y)
        for (int x = 0; x < ramp.cols; ++x)
            ramp.at<uchar>(y, x) = cv::saturate_cast<uchar>(100 + x / 8);
    EXPECT_FALSE(est.estimate(ramp, ramp).ok);
}

// The detector on an image whose corners are known: bright squares on a dark
// ground. Every square corner is found, within a couple of pixels, and
// nothing else.
TEST(Harris, FindsTheCornersOfSquares) {
    cv::Mat img(240, 320, CV_8UC1, cv::Scalar(40));
    std::vector<cv::Point2d> truth;
    for (int y = 40; y < 200; y += 80)
        for (int x = 40; x < 280; x += 80) {
            cv::rectangle(img, cv::Rect(x, y, 40, 40), cv::Scalar(200), cv::FILLED);
            // The corner of a square is between its last pixel and the next.
            for (double cy : {y - 0.5, y + 39.5})
                for (double cx : {x - 0.5, x + 39.5}) truth.emplace_back(cx, cy);
        }
    cv::GaussianBlur(img, img, cv::Size(0, 0), 0.8);
    HarrisEstimator est({});
    est.estimate(img, img);
    const auto& corners = est.corners();
    EXPECT_EQ(corners.size(), truth.size());
    for (const cv::Point2d& t : truth) {
        double nearest = 1e9;
        for (const cv::Point& c : corners)
            nearest = std::min(nearest, std::hypot(c.x - t.x, c.y - t.y));
        // The response of an L-corner peaks ~sigma off the corner along its
        // bisector (Gaussian window 1.5 px); harmless, since a track measures
        // where the patch moved, not where the corner is.
        EXPECT_LT(nearest, 2.5) << "corner at " << t;
    }
}

TEST(Harris, CornersAreSpreadAndBounded) {
    const cv::Mat f = synth::textured_image({320, 240}, 9);
    HarrisOptions o;
    HarrisEstimator est(o);
    est.estimate(f, f);
    const auto& c = est.corners();
    EXPECT_EQ(int(c.size()), o.max_corners);
    expect_corners_apart(c, o.min_distance_px);
}

// The fit is a similarity: a zoom between the frames (which RigidTransform
// cannot report) leaves rotation and translation right, and the tracks of a
// zoom still count as support. (With the scale held at 1 this pair gives no
// estimate at all: the outer tracks are ~4 px off any rigid motion.)
TEST(Harris, ZoomDoesNotBiasRotationOrTranslation) {
    const cv::Mat plane = synth::textured_image({480, 360}, 12);
    const cv::Size size(320, 240);
    const cv::Point2d c = frame_centre(size);
    const cv::Point2d pc = frame_centre(plane.size());
    auto frame = [&](double scale, double angle_rad, cv::Point2d t) {
        const double a = std::cos(angle_rad) * scale, b = std::sin(angle_rad) * scale;
        // Plane point x appears at q = S (x - pc) + c + t: between two such
        // frames the motion is the similarity S about c, then t.
        const cv::Matx23d m(a, -b, c.x + t.x - (a * pc.x - b * pc.y),  //
                            b, a, c.y + t.y - (b * pc.x + a * pc.y));
        cv::Mat out;
        cv::warpAffine(plane, out, cv::Mat(m), size, cv::INTER_CUBIC, cv::BORDER_REFLECT);
        return out;
    };
    const double zoom = 1.03, angle = rad_from_deg(1.0);
    const cv::Point2d shift(2.5, -1.5);
    const cv::Mat a = frame(1.0, 0.0, {0, 0}), b = frame(zoom, angle, shift);
    HarrisEstimator est({});
    const MotionEstimate e = est.estimate(a, b);
    ASSERT_TRUE(e.ok);
    EXPECT_NEAR(e.motion.dx_px, shift.x, 0.1);
    EXPECT_NEAR(e.motion.dy_px, shift.y, 0.1);
    EXPECT_NEAR(deg_from_rad(e.motion.angle_rad), 1.0, 0.05);
    EXPECT_GT(e.confidence, 0.7);
    std::printf("[ errors   ] dx %+.3f dy %+.3f px, angle %+.4f deg, confidence %.2f\n",
                e.motion.dx_px - shift.x, e.motion.dy_px - shift.y,
                deg_from_rad(e.motion.angle_rad) - 1.0, e.confidence);
}

// A few small bright spots that do not move (an LED, an on-screen-display
// dot, a logo) have a Harris response far above any texture corner (R grows
// with contrast^4). Thresholding at a fraction of the single strongest
// response kept only the spots, so the frame went unestimated (9 of 30
// frames with one spot, 1 of 30 with five, on the element's meta test);
// the threshold now takes a low-ranked strong corner as its reference.
TEST(Harris, StaticBrightSpotsDoNotSilenceTheFrame) {
    const cv::Mat plane = synth::textured_image({400, 300}, 21);
    const cv::Point2d shift(3.25, -2.5);
    cv::Mat a = plane(cv::Rect(40, 30, 320, 240)).clone(), b;
    const cv::Matx23d m(1, 0, shift.x, 0, 1, shift.y);
    cv::warpAffine(plane(cv::Rect(40, 30, 320, 240)), b, cv::Mat(m), a.size(), cv::INTER_CUBIC,
                   cv::BORDER_REFLECT);
    for (int spots : {1, 5}) {
        SCOPED_TRACE(spots);
        cv::Mat sa = a.clone(), sb = b.clone();
        for (int i = 0; i < spots; ++i) {
            const cv::Point p(50 + 50 * i, 40 + 30 * i);
            for (cv::Mat* f : {&sa, &sb}) {
                cv::rectangle(*f, cv::Rect(p - cv::Point(4, 4), cv::Size(9, 9)), cv::Scalar(0),
                              cv::FILLED);
                cv::circle(*f, p, 2, cv::Scalar(255), cv::FILLED);
            }
        }
        HarrisEstimator est({});
        const MotionEstimate e = est.estimate(sa, sb);
        ASSERT_TRUE(e.ok);
        EXPECT_GT(int(est.corners().size()), 50);
        EXPECT_NEAR(e.motion.dx_px, shift.x, 0.15);
        EXPECT_NEAR(e.motion.dy_px, shift.y, 0.15);
        EXPECT_NEAR(deg_from_rad(e.motion.angle_rad), 0.0, 0.05);
    }
}

// Larger motion than the fine search covers (search_radius_px = 4): the
// coarse level carries it. 14 analysis pixels are 28 at full resolution.
TEST(Harris, CoarseLevelCarriesLargeMotion) {
    synth::SyntheticScene scene({320, 240}, 14);
    const RigidTransform pose0{0, 0, 0}, pose1{14.0, -10.5, rad_from_deg(2.0)};
    const RigidTransform truth = synth::motion_between(pose0, pose1);
    HarrisEstimator est({});
    const MotionEstimate e = est.estimate(scene.render(pose0, 0), scene.render(pose1, 1));
    ASSERT_TRUE(e.ok);
    expect_motion_near(e, truth, 0.1, 0.05);
    EXPECT_GT(e.confidence, 0.7);

    // Without the coarse level the same motion is out of reach.
    HarrisOptions fine_only;
    fine_only.coarse_width_px = 0;
    HarrisEstimator lost(fine_only);
    const MotionEstimate l = lost.estimate(scene.render(pose0, 0), scene.render(pose1, 1));
    EXPECT_TRUE(!l.ok || std::abs(l.motion.dx_px - truth.dx_px) > 1.0);
}

// Beyond the coarse search too (2 x 8 + 4 = 20 analysis px): the extreme
// shake of 10 fps footage moves 22 px between two frames (bench/compare
// extreme-shake, seed 3, frame 37, 45 px at full resolution). The coarse
// level is searched again twice as far; before, there was no estimate and
// the frame was held.
TEST(Harris, CoarseSearchWidensForMotionBeyondIt) {
    synth::SyntheticScene scene({320, 240}, 14);
    for (const RigidTransform& pose1 :
         {RigidTransform{8.0, 22.0, rad_from_deg(-1.4)}, RigidTransform{-25.0, -6.0, 0.0}}) {
        const RigidTransform pose0{0, 0, 0};
        const RigidTransform truth = synth::motion_between(pose0, pose1);
        HarrisEstimator est({});
        const MotionEstimate e = est.estimate(scene.render(pose0, 0), scene.render(pose1, 1));
        ASSERT_TRUE(e.ok);
        expect_motion_near(e, truth, 0.1, 0.05);
        EXPECT_GT(e.confidence, 0.7);
    }
}
