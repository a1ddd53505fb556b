// src/estimators/patch_match: the SSD costs against a plain scalar
// reference (bit for bit: the float costs come from the AVX2 or baseline
// clone the CPU picked, and both promise the reference's lane arithmetic),
// match_patch_best against match_patch, and known shifts found.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "estimators/patch_match.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;

namespace {

// The CV_32F cost as patch_match.hpp specifies it, one scalar at a time:
// per template row, lane l sums the squares of elements l, l + 8, ... in
// order, and the lanes are added as ((s0 + s4) + (s2 + s6)) + ((s1 + s5) +
// (s3 + s7)); the row sums are added in order.
float reference_cost(const cv::Mat& image, const cv::Mat& templ, int x0, int y0) {
    float total = 0;
    for (int r = 0; r < templ.rows; ++r) {
        float s[8] = {};
        for (int i = 0; i < templ.cols; ++i) {
            const float d = image.at<float>(y0 + r, x0 + i) - templ.at<float>(r, i);
            s[i % 8] += d * d;
        }
        total += ((s[0] + s[4]) + (s[2] + s[6])) + ((s[1] + s[5]) + (s[3] + s[7]));
    }
    return total;
}

// The CV_8U cost: the exact integer SSD.
float reference_cost_u8(const cv::Mat& image, const cv::Mat& templ, int x0, int y0) {
    std::int64_t total = 0;
    for (int r = 0; r < templ.rows; ++r)
        for (int i = 0; i < templ.cols; ++i) {
            const int d = int(image.at<uchar>(y0 + r, x0 + i)) - int(templ.at<uchar>(r, i));
            total += d * d;
        }
    return float(total);
}

// Entries of the cost map of a search around `centre` that differ from
// `reference` (bit for bit).
template <typename Reference>
int mismatches(const cv::Mat& ssd, const cv::Mat& image, const cv::Mat& templ, cv::Point centre,
               int radius, Reference reference) {
    const int half = templ.cols / 2;
    const int x0 = centre.x - radius - half, y0 = centre.y - radius - half;
    int count = 0;
    for (int y = 0; y < ssd.rows; ++y)
        for (int x = 0; x < ssd.cols; ++x)
            count += ssd.at<float>(y, x) != reference(image, templ, x0 + x, y0 + y);
    return count;
}

// A frame like the anisotropy estimator's: zero mean, unit spread, CV_32F.
cv::Mat normalised(const cv::Mat& grey) {
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey, mean, stddev);
    cv::Mat out;
    grey.convertTo(out, CV_32F, 1.0 / stddev[0], -mean[0] / stddev[0]);
    return out;
}

void expect_same_match(const PatchMatch& a, const PatchMatch& b) {
    EXPECT_EQ(a.ok, b.ok);
    EXPECT_EQ(a.at, b.at);
    EXPECT_EQ(a.best_ssd, b.best_ssd);
    EXPECT_EQ(a.position.x, b.position.x);
    EXPECT_EQ(a.position.y, b.position.y);
}

// `image` shifted by (dx, dy): out(p) = image(p - shift), bilinear.
cv::Mat shifted(const cv::Mat& image, double dx, double dy) {
    cv::Mat out;
    cv::warpAffine(image, out, cv::Mat(cv::Matx23d(1, 0, dx, 0, 1, dy)), image.size(),
                   cv::INTER_LINEAR, cv::BORDER_REFLECT);
    return out;
}

}  // namespace

// Every cost of the map, for template widths that fill whole vectors, leave
// a partial last vector, or fit in one, against the reference to the bit.
TEST(PatchMatch, FloatCostsAreTheReferenceBitForBit) {
    const cv::Mat image = normalised(synth::textured_image({160, 120}, 3));
    const cv::Point centre(80, 60);
    const int radius = 6;
    for (int side : {3, 5, 9, 11, 15, 17, 25}) {
        SCOPED_TRACE(side);
        const int half = side / 2;
        const cv::Mat templ =
            image(cv::Rect(centre.x - half + 2, centre.y - half - 1, side, side)).clone();
        cv::Mat ssd;
        const PatchMatch m = match_patch(image, templ, centre, radius, ssd);
        ASSERT_EQ(ssd.rows, 2 * radius + 1);
        ASSERT_EQ(ssd.cols, 2 * radius + 1);
        EXPECT_EQ(mismatches(ssd, image, templ, centre, radius, reference_cost), 0);
        // The template came from (+2, -1): found there, exactly (cost 0).
        ASSERT_TRUE(m.ok);
        EXPECT_EQ(m.at, cv::Point(radius + 2, radius - 1));
        EXPECT_EQ(m.best_ssd, 0.0);
    }
}

TEST(PatchMatch, ByteCostsAreTheExactSsd) {
    const cv::Mat image = synth::textured_image({160, 120}, 4);
    const cv::Point centre(70, 50);
    const int radius = 5;
    for (int side : {5, 8, 11, 16}) {
        SCOPED_TRACE(side);
        const int half = side / 2;
        const cv::Mat templ =
            image(cv::Rect(centre.x - half - 3, centre.y - half + 2, side, side)).clone();
        cv::Mat ssd;
        match_patch(image, templ, centre, radius, ssd);
        EXPECT_EQ(mismatches(ssd, image, templ, centre, radius, reference_cost_u8), 0);
    }
}

// match_patch_best stops sums early and pre-screens eight positions at a
// time; whatever the first guess, it must find the minimum match_patch
// finds, with the same cost and sub-pixel position. Real matches (a patch
// of the other frame), noise, and a periodic image whose costs tie exactly
// (the first in raster order wins in both).
TEST(PatchMatch, BestOnlyEqualsTheFullMap) {
    const cv::Mat a = synth::textured_image({200, 150}, 5);
    cv::Mat b = shifted(a, 2.4, -1.7);
    cv::Mat noise(150, 200, CV_8UC1);
    cv::RNG rng(9);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    cv::Mat periodic(150, 200, CV_8UC1);
    for (int y = 0; y < periodic.rows; ++y)
        for (int x = 0; x < periodic.cols; ++x)
            periodic.at<uchar>(y, x) = uchar(((x % 4) + 3 * (y % 3)) * 20);
    const std::vector<std::pair<cv::Mat, cv::Mat>> pairs = {
        {a, b}, {noise, a}, {periodic, periodic}};
    int compared = 0;
    for (const auto& [prev, curr] : pairs)
        for (bool as_float : {false, true}) {
            const cv::Mat p = as_float ? normalised(prev) : prev,
                          c = as_float ? normalised(curr) : curr;
            for (int side : {11, 15}) {
                const int half = side / 2;
                for (const cv::Point corner :
                     {cv::Point(40, 40), cv::Point(100, 75), cv::Point(150, 100)}) {
                    const cv::Mat templ = p(cv::Rect(corner.x - half, corner.y - half, side, side));
                    for (const cv::Point guess :
                         {corner, corner + cv::Point(7, -5), cv::Point(0, 0)}) {
                        SCOPED_TRACE(testing::Message()
                                     << "float " << as_float << " side " << side << " corner "
                                     << corner << " guess " << guess);
                        cv::Mat ssd;
                        const PatchMatch full = match_patch(c, templ, corner, 20, ssd);
                        expect_same_match(match_patch_best(c, templ, corner, 20, guess), full);
                        ++compared;
                    }
                }
            }
        }
    EXPECT_EQ(compared, 108);
}

// Known shifts of a smooth textured frame, in 8-bit and normalised float:
// the integer minimum at the nearest whole shift; the sub-pixel position
// within 0.1 px of a whole shift (the parabola through the costs of an
// asymmetric patch is off-centre even at its exact minimum: 0.055 px
// here), and of a fractional one within 0.25 px: a parabola through SSD costs is drawn towards the integer minimum (pixel
// locking; Shimizu and Okutomi, "Sub-pixel estimation error cancellation
// on area-based matching", IJCV 63(3), 2005), 0.11-0.17 px here, which the
// estimators average out over their corners.
TEST(PatchMatch, FindsKnownShifts) {
    cv::Mat plane;
    cv::GaussianBlur(synth::textured_image({240, 180}, 6), plane, cv::Size(0, 0), 1.0);
    const cv::Point corner(120, 90);
    for (const cv::Point2d shift :
         {cv::Point2d(3, -2), cv::Point2d(-5.4, 1.25), cv::Point2d(0.3, 6.7)})
        for (bool as_float : {false, true}) {
            SCOPED_TRACE(testing::Message() << shift << " float " << as_float);
            const cv::Mat prev = as_float ? normalised(plane) : plane;
            const cv::Mat moved = shifted(plane, shift.x, shift.y);
            const cv::Mat curr = as_float ? normalised(moved) : moved;
            const cv::Mat templ = prev(cv::Rect(corner.x - 7, corner.y - 7, 15, 15));
            cv::Mat ssd;
            for (const PatchMatch& m : {match_patch(curr, templ, corner, 10, ssd),
                                        match_patch_best(curr, templ, corner, 10, corner)}) {
                ASSERT_TRUE(m.ok);
                EXPECT_EQ(m.at, cv::Point(10 + int(std::lround(shift.x)),
                                          10 + int(std::lround(shift.y))));
                const bool whole = shift.x == std::round(shift.x) && shift.y == std::round(shift.y);
                EXPECT_NEAR(m.position.x, corner.x + shift.x, whole ? 0.1 : 0.25);
                EXPECT_NEAR(m.position.y, corner.y + shift.y, whole ? 0.1 : 0.25);
            }
        }
}

// No answer where there is none to give: a minimum on the border of the
// searched window (the true one may lie beyond it), a window clipped by the
// image to fewer than 3x3 positions.
TEST(PatchMatch, NotOkOnTheWindowBorderOrWithoutRoom) {
    const cv::Mat image = synth::textured_image({200, 150}, 7);
    const cv::Mat moved = shifted(image, 8, 0);
    const cv::Mat templ = image(cv::Rect(93, 68, 15, 15));
    cv::Mat ssd;
    EXPECT_FALSE(match_patch(moved, templ, {100, 75}, 4, ssd).ok);
    EXPECT_FALSE(match_patch_best(moved, templ, {100, 75}, 4, {100, 75}).ok);
    EXPECT_TRUE(match_patch(moved, templ, {100, 75}, 10, ssd).ok);
    const cv::Mat tiny = image(cv::Rect(0, 0, 16, 16));
    EXPECT_FALSE(match_patch(tiny, templ, {8, 8}, 5, ssd).ok);
    EXPECT_FALSE(match_patch_best(tiny, templ, {8, 8}, 5, {8, 8}).ok);
}

namespace {

// The row-sum bound of the float search (successive elimination) is tight
// on smooth texture and loose on fine: zero-mean, unit-variance float frames, as method=anisotropy matches them:
// smooth (blurred) and fine (white noise) texture, and a shifted copy.
void blurred_frames(double blur_px, std::uint64_t seed, cv::Mat& a, cv::Mat& b) {
    cv::RNG rng(seed);
    cv::Mat noise(160, 200, CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0, 1);
    if (blur_px > 0) cv::GaussianBlur(noise, noise, cv::Size(0, 0), blur_px);
    cv::Scalar mean, sd;
    cv::meanStdDev(noise, mean, sd);
    a = (noise - mean[0]) / sd[0];
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0.01, 2.4, -0.01, 1, -1.7);
    cv::warpAffine(a, b, shift, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::Mat n2(a.size(), CV_32F);
    rng.fill(n2, cv::RNG::NORMAL, 0, 0.05);
    b += n2;
}

}  // namespace

TEST(PatchMatch, BestOnlyEqualsTheFullMapOnSmoothAndFineTexture) {
    const int half = 7, radius = 20;
    int compared = 0;
    for (double blur : {0.0, 1.0, 3.0}) {
        cv::Mat a, b, ssd;
        blurred_frames(blur, 7 + std::uint64_t(blur * 10), a, b);
        cv::RNG rng(99);
        for (int k = 0; k < 40; ++k) {
            const cv::Point p(rng.uniform(half, a.cols - half), rng.uniform(half, a.rows - half));
            const cv::Mat templ = a(cv::Rect(p.x - half, p.y - half, 2 * half + 1, 2 * half + 1));
            const cv::Point guess = p + cv::Point(rng.uniform(-4, 5), rng.uniform(-4, 5));
            const PatchMatch full = match_patch(b, templ, p, radius, ssd);
            const PatchMatch best = match_patch_best(b, templ, p, radius, guess);
            ASSERT_EQ(full.ok, best.ok) << "blur " << blur << " corner " << k;
            if (!full.ok) continue;
            EXPECT_EQ(full.at, best.at) << "blur " << blur << " corner " << k;
            EXPECT_EQ(full.best_ssd, best.best_ssd);
            EXPECT_EQ(full.position, best.position);
            ++compared;
        }
    }
    EXPECT_GT(compared, 60);
}
