// border=crop and border=adaptive-zoom: the covering zoom is the smallest
// that hides every border pixel, crop hides the borders of every correction
// in its range, adaptive-zoom never changes faster than zoom-speed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "disstab/compensator.hpp"
#include "disstab/stabilizer.hpp"
#include "synthetic/synthetic_scene.hpp"
#include "warp/affine_compensator.hpp"
#include "warp/frame_renderer.hpp"
#include "warp/zoom_policy.hpp"

using namespace disstab;

namespace {

const cv::Size kSize(640, 480);

// How far the source of an output corner lies outside the centres of the
// frame's edge pixels (<= 0: inside), for correction c then zoom z.
double worst_corner_excess(const RigidTransform& c, double z, cv::Size size) {
    const cv::Point2d centre = frame_centre(size);
    const ZoomedTransform back = inverse(ZoomedTransform{c, z});
    double worst = -1e9;
    for (double x : {0.0, size.width - 1.0})
        for (double y : {0.0, size.height - 1.0}) {
            const cv::Point2d p = apply(back, {x, y}, centre);
            worst =
                std::max({worst, -p.x, p.x - (size.width - 1.0), -p.y, p.y - (size.height - 1.0)});
        }
    return worst;
}

// A texture with no pixel darker than 30 (black borders are 0).
cv::Mat bright_texture(cv::Size size, std::uint64_t seed) {
    cv::Mat t = synth::textured_image(size, seed), out;
    t.convertTo(out, CV_8U, 190.0 / 255.0, 30.0);
    return out;
}

// A FrameResult with this correction (the border zoom is decided by the policy).
FrameResult result_with(const RigidTransform& correction, double zoom, cv::Size size) {
    FrameResult r;
    r.size = size;
    r.analysed = true;
    r.correction = correction;
    r.zoom = zoom;
    return r;
}

int count_black(const cv::Mat& m) {
    return int(m.total()) - cv::countNonZero(m);
}

}  // namespace

TEST(CoveringZoom, ShiftAloneHasTheClosedForm) {
    // A 32 px shift in x: the left output edge must reach 32 px into the
    // frame, e / (e - 32) with e = 319.5 from the centre to the edge pixel.
    const double z = covering_zoom({32, 0, 0}, kSize, 2.0);
    EXPECT_NEAR(z, 319.5 / (319.5 - 32.0), 1e-12);
    EXPECT_EQ(covering_zoom({}, kSize, 2.0), 1.0);
    // Beyond half the frame no zoom is enough: the cap.
    EXPECT_EQ(covering_zoom({400, 0, 0}, kSize, 1.5), 1.5);
    EXPECT_EQ(covering_zoom({100, 0, 0}, kSize, 1.2), 1.2);
}

TEST(CoveringZoom, CoversEveryPixelAndIsTheSmallestThatDoes) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> shift(-30, 30), angle(-3, 3);
    cv::Mat mask;
    for (int i = 0; i < 200; ++i) {
        const RigidTransform c{shift(rng), shift(rng), rad_from_deg(angle(rng))};
        const double z = covering_zoom(c, kSize, 2.0);
        ASSERT_GE(z, 1.0);
        ASSERT_LT(z, 2.0);
        // every output pixel has a source ...
        EXPECT_LE(worst_corner_excess(c, z, kSize), 1e-9) << i;
        coverage_mask({c, z}, kSize, {}, kSize, mask);
        EXPECT_EQ(count_black(mask), 0) << i;
        // ... and a zoom 0.01% smaller leaves a corner without one
        if (z > 1.0) {
            EXPECT_GT(worst_corner_excess(c, z * (1 - 1e-4), kSize), 1e-3) << i;
        }
    }
}

TEST(ZoomPolicy, OtherBordersNeverZoom) {
    for (BorderKind k : {BorderKind::Black, BorderKind::Replicate, BorderKind::Reflect,
                         BorderKind::FillPrevious}) {
        BorderOptions o;
        o.kind = k;
        ZoomPolicy p(o, {});
        EXPECT_EQ(p.next({{20, 10, 0.02}, 1.0}, kSize), 1.0);
    }
}

TEST(ZoomPolicy, CropWithAPercentIsFixed) {
    BorderOptions o;
    o.kind = BorderKind::Crop;
    o.zoom_percent = 10;
    ZoomPolicy p(o, {});
    for (double dx : {0.0, 40.0, -5.0}) EXPECT_DOUBLE_EQ(p.next({{dx, 0, 0}, 1.0}, kSize), 1.1);
}

// Ground truth on pixels: every correction inside the limit box, rendered
// with border=crop and the automatic zoom, shows no border pixel at all.
TEST(ZoomPolicy, CropFromTheLimitsHidesEveryBorderOfTheRange) {
    const CorrectionLimits limits{12.0, 8.0, 1.5};
    BorderOptions o;
    o.kind = BorderKind::Crop;
    ZoomPolicy policy(o, limits);
    const cv::Mat in = bright_texture(kSize, 3);
    AffineCompensator comp;
    FrameRenderer renderer;
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<RigidTransform> corrections;
    for (double sx : {-1.0, 1.0})
        for (double sy : {-1.0, 1.0})
            for (double sa : {-1.0, 1.0})
                corrections.push_back({sx * 12, sy * 8, rad_from_deg(sa * 1.5)});
    for (int i = 0; i < 40; ++i)
        corrections.push_back({12 * u(rng), 8 * u(rng), rad_from_deg(1.5 * u(rng))});
    double first = 0;
    for (std::size_t i = 0; i < corrections.size(); ++i) {
        const double z = policy.next({corrections[i], 1.0}, kSize);
        if (i == 0) first = z;
        EXPECT_EQ(z, first) << "the crop zoom is fixed from the first frame";
        std::vector<cv::Mat> ins{in}, outs{cv::Mat(kSize, CV_8UC1)};
        renderer.render(comp, BorderKind::Crop, result_with(corrections[i], z, kSize), ins, outs,
                        kSize, {{{}, cv::Scalar(0)}});
        EXPECT_EQ(count_black(outs[0]), 0) << "correction " << i;
    }
    EXPECT_GT(first, 1.0);
    // The zoom is that of the worst vertex of the box, not more.
    double worst = 1.0;
    for (std::size_t i = 0; i < 8; ++i)
        worst = std::max(worst, covering_zoom(corrections[i], kSize, 2.0));
    EXPECT_NEAR(first, worst, 1e-12);
    // Without the zoom the same corrections do show borders.
    std::vector<cv::Mat> ins{in}, outs{cv::Mat(kSize, CV_8UC1)};
    renderer.render(comp, BorderKind::Black, result_with(corrections[0], 1.0, kSize), ins, outs,
                    kSize, {{{}, cv::Scalar(0)}});
    EXPECT_GT(count_black(outs[0]), 1000);
}

// Automatic crop without limits: measured over the warm-up, never
// decreasing, then held; it hides the borders of 95% of the warm-up frames.
TEST(ZoomPolicy, CropMeasuresOverTheWarmUpThenHolds) {
    BorderOptions o;
    o.kind = BorderKind::Crop;
    ZoomPolicy policy(o, {});
    std::mt19937 rng(21);
    std::normal_distribution<double> shift(0, 6), angle(0, 0.4);
    std::vector<double> needed, zooms;
    for (int i = 0; i < 200; ++i) {
        const RigidTransform c =
            i < o.warmup_frames ? RigidTransform{shift(rng), shift(rng), rad_from_deg(angle(rng))}
                                : RigidTransform{3 * shift(rng), 3 * shift(rng), 0};
        if (i < o.warmup_frames) needed.push_back(covering_zoom(c, kSize, 1.5));
        zooms.push_back(policy.next({c, 1.0}, kSize));
        if (i > 0) {
            EXPECT_GE(zooms[i], zooms[i - 1]) << i;
            EXPECT_LE(zooms[i] - zooms[i - 1], o.warmup_speed_percent / 100 + 1e-12) << i;
        }
    }
    // held: the second half is one value
    for (int i = 100; i < 200; ++i) EXPECT_EQ(zooms[i], zooms[100]);
    std::sort(needed.begin(), needed.end());
    const double held = zooms.back();
    const auto covered =
        std::count_if(needed.begin(), needed.end(), [&](double n) { return n <= held + 1e-12; });
    EXPECT_GE(double(covered) / needed.size(), 0.93);
    EXPECT_LE(held, needed.back() + 1e-12) << "no more zoom than the largest measured";
    EXPECT_GT(held, 1.01);
}

// adaptive-zoom: the zoom follows the needed zoom with |dzoom| <= zoom-speed
// per frame, in both directions (out at half speed), and reaches it once it
// holds.
TEST(ZoomPolicy, AdaptiveZoomChangesAtMostZoomSpeedPerFrame) {
    for (double speed : {0.25, 1.0, 0.05}) {
        BorderOptions o;
        o.kind = BorderKind::AdaptiveZoom;
        o.zoom_speed_percent = speed;
        ZoomPolicy policy(o, {});
        std::mt19937 rng(4);
        std::normal_distribution<double> jitter(0, 3);
        double previous = 1.0, max_step = 0, max_needed = 1.0;
        std::vector<double> zooms;
        const int n = 600;
        for (int i = 0; i < n; ++i) {
            // still, a sudden large correction, jitter, back to still
            RigidTransform c;
            if (i >= 20 && i < 300) c = {25, -10, rad_from_deg(1.0)};
            if (i >= 300 && i < 400) c = {jitter(rng), jitter(rng), 0};
            const double z = policy.next({c, 1.0}, kSize);
            if (i >= 20 && i < 300) max_needed = covering_zoom(c, kSize, 1.5);
            max_step = std::max(max_step, std::abs(z - previous));
            EXPECT_LE(std::abs(z - previous), speed / 100 + 1e-12)
                << "speed " << speed << " frame " << i;
            EXPECT_GE(z, 1.0);
            previous = z;
            zooms.push_back(z);
        }
        std::printf(
            "adaptive-zoom zoom-speed=%.2f%%: max |dzoom|/frame = %.6f (bound %.6f), "
            "covering zoom of the step %.4f\n",
            speed, max_step, speed / 100, max_needed);
        EXPECT_GT(max_step, 0.9 * speed / 100) << "the step is big enough to use the full speed";
        const int frames_to_reach = int(std::ceil((max_needed - 1.0) / (speed / 100)));
        if (20 + frames_to_reach < 299) {
            EXPECT_NEAR(zooms[299], max_needed, 1e-9) << speed;
        }
        // zooms back out after the correction is gone (hold + ramp)
        if (speed >= 0.25) {
            EXPECT_NEAR(zooms.back(), 1.0, 1e-9) << speed;
        }
    }
}

// Pumping: 30 s of shake (a smoothed correction of ~6 px, 0.5 deg). A zoom
// that merely follows the needed zoom at the rate bound reverses direction
// ~48 times (1.6 a second); the hold, the release band and the slower
// release must keep it under 30, and the zoom must still return to 1 when
// the shake stops.
TEST(ZoomPolicy, AdaptiveZoomDoesNotPump) {
    for (std::uint32_t seed : {3u, 4u}) {
        BorderOptions o;
        o.kind = BorderKind::AdaptiveZoom;
        ZoomPolicy policy(o, {});
        std::mt19937 rng(seed);
        std::normal_distribution<double> shift(0, 6), angle(0, 0.5);
        double cx = 0, cy = 0, ca = 0, previous = 1.0, last_dz = 0, variation = 0, mean = 0;
        int reversals = 0, bordered = 0;
        const int n = 900;
        for (int i = 0; i < n + 200; ++i) {
            if (i < n) {
                cx = 0.7 * cx + 0.6 * shift(rng);
                cy = 0.7 * cy + 0.6 * shift(rng);
                ca = 0.7 * ca + 0.6 * angle(rng);
            } else {
                cx = cy = ca = 0;
            }
            const RigidTransform c{cx, cy, rad_from_deg(ca)};
            const double z = policy.next({c, 1.0}, kSize), dz = z - previous;
            ASSERT_LE(std::abs(dz), o.zoom_speed_percent / 100 + 1e-12);
            if (dz != 0 && last_dz != 0 && (dz > 0) != (last_dz > 0)) ++reversals;
            if (dz != 0) last_dz = dz;
            variation += std::abs(dz);
            if (i < n) {
                mean += z / n;
                bordered += covering_zoom(c, kSize, 1.5) > z + 1e-12;
            }
            previous = z;
        }
        std::printf(
            "adaptive-zoom over %d frames of shake (seed %u): %d reversals, total variation %.3f, "
            "%d frames with a border, mean zoom %.4f, final %.4f\n",
            n, seed, reversals, variation, bordered, mean, previous);
        EXPECT_LT(reversals, 30) << seed;
        EXPECT_LT(bordered, n / 15) << seed;
        EXPECT_NEAR(previous, 1.0, 1e-12) << seed;
    }
}

TEST(ZoomPolicy, AdaptiveZoomIsCappedByZoomPercent) {
    BorderOptions o;
    o.kind = BorderKind::AdaptiveZoom;
    o.zoom_percent = 5;
    o.zoom_speed_percent = 5;
    ZoomPolicy policy(o, {});
    double z = 1;
    for (int i = 0; i < 50; ++i) z = policy.next({{60, 0, 0}, 1.0}, kSize);
    EXPECT_DOUBLE_EQ(z, 1.05);
}

TEST(ZoomPolicy, TheCorrectionsOwnZoomCounts) {
    // A correction that zooms 1.2x by itself needs no border zoom for a
    // shift that 1.2x already hides.
    BorderOptions o;
    o.kind = BorderKind::AdaptiveZoom;
    o.zoom_speed_percent = 5;
    ZoomPolicy policy(o, {});
    double z = 0;
    for (int i = 0; i < 20; ++i) z = policy.next({{10, 0, 0}, 1.2}, kSize);
    EXPECT_DOUBLE_EQ(z, 1.0);
}

TEST(ZoomPolicy, AChangeOfOptionsRestartsFromOne) {
    BorderOptions o;
    o.kind = BorderKind::AdaptiveZoom;
    o.zoom_speed_percent = 1;
    ZoomPolicy policy(o, {});
    for (int i = 0; i < 10; ++i) policy.next({{30, 0, 0}, 1.0}, kSize);
    const double z = policy.zoom();
    EXPECT_NEAR(z, 1.10, 1e-9);
    policy.configure(o, {});  // the same: keeps going
    EXPECT_EQ(policy.zoom(), z);
    o.zoom_speed_percent = 0.5;
    policy.configure(o, {});
    EXPECT_EQ(policy.zoom(), 1.0);
    EXPECT_NEAR(policy.next({{30, 0, 0}, 1.0}, kSize), 1.005, 1e-12);
}
