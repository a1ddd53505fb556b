#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "synthetic/synthetic_scene.hpp"
#include "warp/affine_compensator.hpp"

using namespace disstab;

TEST(Compensator, IdentityCopiesExactly) {
    const cv::Mat src = synth::textured_image({64, 48}, 3);
    cv::Mat dst(src.size(), src.type(), cv::Scalar(7));
    AffineCompensator().warp_plane(src, dst, {}, src.size(), {}, cv::Scalar(0));
    EXPECT_EQ(cv::norm(src, dst, cv::NORM_INF), 0.0);
}

TEST(Compensator, IntegerShiftMovesPixelsAndFillsBlack) {
    const cv::Mat src = synth::textured_image({64, 48}, 3);
    cv::Mat dst(src.size(), src.type());
    AffineCompensator().warp_plane(src, dst, {5, -3, 0}, src.size(), {}, cv::Scalar(16));
    // A point p of the input lands at p + (5, -3).
    EXPECT_EQ(dst.at<uchar>(10, 20), src.at<uchar>(13, 15));
    EXPECT_EQ(dst.at<uchar>(40, 63), src.at<uchar>(43, 58));
    EXPECT_EQ(dst.at<uchar>(20, 2), 16);   // uncovered on the left
    EXPECT_EQ(dst.at<uchar>(46, 30), 16);  // uncovered at the bottom
}

TEST(Compensator, SubsampledPlaneFollowsFullResolutionWarp) {
    // Warping a 2x2-subsampled copy must equal subsampling the warped frame.
    const cv::Mat full = synth::textured_image({320, 240}, 9);
    const RigidTransform corr{6.0, -4.0, rad_from_deg(2.0)};
    AffineCompensator comp;
    cv::Mat warped_full(full.size(), full.type());
    comp.warp_plane(full, warped_full, corr, full.size(), {}, cv::Scalar(0));
    cv::Mat half, warped_half_ref;
    cv::resize(full, half, {160, 120}, 0, 0, cv::INTER_AREA);
    cv::resize(warped_full, warped_half_ref, {160, 120}, 0, 0, cv::INTER_AREA);
    cv::Mat warped_half(half.size(), half.type());
    comp.warp_plane(half, warped_half, corr, full.size(), {2, 2}, cv::Scalar(0));
    const cv::Rect inner(20, 20, 120, 80);
    cv::Mat diff;
    cv::absdiff(warped_half(inner), warped_half_ref(inner), diff);
    EXPECT_LT(cv::mean(diff)[0], 2.0);
}

TEST(Compensator, RefusesInPlace) {
    cv::Mat img = synth::textured_image({32, 32}, 1);
    EXPECT_THROW(AffineCompensator().warp_plane(img, img, {1, 0, 0}, img.size(), {}, cv::Scalar(0)),
                 std::invalid_argument);
}

// The translation fast path must give exactly what cv::warpAffine gives:
// every fraction of 1/32 px, integer shifts, shifts beyond the frame, 1, 2
// and 4 channels, each edge mode, border value per channel.
TEST(Compensator, TranslationFastPathIsBitIdenticalToWarpAffine) {
    cv::RNG rng(7);
    const int modes[] = {cv::BORDER_CONSTANT, cv::BORDER_REPLICATE, cv::BORDER_REFLECT_101};
    for (int cn : {1, 2, 4}) {
        cv::Mat src(37, 53, CV_8UC(cn));
        rng.fill(src, cv::RNG::UNIFORM, 0, 256);
        const cv::Scalar border(16, 128, 200, 255);
        for (int mode : modes) {
            for (int trial = 0; trial < 120; ++trial) {
                double tx = rng.uniform(-6.0, 6.0), ty = rng.uniform(-6.0, 6.0);
                if (trial % 10 == 0) tx = std::round(tx);
                if (trial % 15 == 0) ty = std::round(ty);
                if (trial == 7) tx = 60.0;         // entirely outside
                if (trial == 8) ty = -0.5 / 1024;  // rounding at the grid
                cv::Mat expected, got(src.size(), src.type(), cv::Scalar::all(3));
                const cv::Matx23d m(1, 0, tx, 0, 1, ty);
                cv::warpAffine(src, expected, cv::Mat(m), src.size(),
                               cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, mode, border);
                translate_plane(src, got, tx, ty, mode, border);
                ASSERT_EQ(cv::norm(expected, got, cv::NORM_INF), 0.0)
                    << "cn " << cn << " mode " << mode << " shift " << tx << ", " << ty;
            }
        }
    }
}

// And through the compensator, with a subsampled plane and a view with a
// stride wider than the row.
TEST(Compensator, TranslationWarpMatchesGeneralPathOnViews) {
    const cv::Mat big = synth::textured_image({96, 64}, 5);
    const cv::Mat src = big(cv::Rect(3, 2, 80, 60));
    cv::Mat out_big(64, 96, CV_8UC1, cv::Scalar(1));
    cv::Mat dst = out_big(cv::Rect(5, 1, 80, 60));
    const RigidTransform shift{2.37, -1.61, 0.0};
    AffineCompensator().warp_plane(src, dst, shift, {160, 120}, {2, 2}, cv::Scalar(128));
    cv::Mat expected;
    cv::warpAffine(src, expected, cv::Mat(plane_inverse_map(shift, {160, 120}, {2, 2})), src.size(),
                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, cv::Scalar(128));
    EXPECT_EQ(cv::norm(expected, dst, cv::NORM_INF), 0.0);
}

// The one-channel general warp (rotation, zoom) must also give exactly what
// cv::warpAffine gives: small and large angles, zooms, every edge mode,
// widths that are not a multiple of the 8-pixel blocks, views.
TEST(Compensator, AffineC1IsBitIdenticalToWarpAffine) {
    cv::RNG rng(11);
    const int modes[] = {cv::BORDER_CONSTANT, cv::BORDER_REPLICATE, cv::BORDER_REFLECT_101};
    const cv::Size sizes[] = {{53, 37}, {7, 5}, {160, 90}, {1, 1}};
    for (cv::Size size : sizes) {
        cv::Mat big(size.height + 4, size.width + 6, CV_8UC1);
        rng.fill(big, cv::RNG::UNIFORM, 0, 256);
        const cv::Mat src = big(cv::Rect(3, 2, size.width, size.height));
        for (int mode : modes) {
            for (int trial = 0; trial < 60; ++trial) {
                const double a = trial < 30 ? rng.uniform(-0.02, 0.02) : rng.uniform(-0.6, 0.6);
                const double z = trial % 3 == 0 ? rng.uniform(0.9, 1.1) : 1.0;
                const cv::Matx23d m(z * std::cos(a), -z * std::sin(a), rng.uniform(-8.0, 8.0),
                                    z * std::sin(a), z * std::cos(a), rng.uniform(-8.0, 8.0));
                cv::Mat expected;
                cv::warpAffine(src, expected, cv::Mat(m), src.size(),
                               cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, mode, cv::Scalar(16));
                cv::Mat got_big(big.size(), CV_8UC1, cv::Scalar(3));
                cv::Mat got = got_big(cv::Rect(1, 1, size.width, size.height));
                warp_affine_c1(src, got, m, mode, cv::Scalar(16));
                ASSERT_EQ(cv::norm(expected, got, cv::NORM_INF), 0.0)
                    << size << " mode " << mode << " trial " << trial;
            }
        }
    }
}

// The border check (src/trust/border_probe.cpp) warps only its ring: a
// region of the output must get exactly the pixels cv::warpAffine gives the
// whole frame there (bilinear and nearest-neighbour coverage, constant
// border), for the forward matrix the check builds (inverted as
// cv::warpAffine inverts it), at any place and size of the region.
TEST(Compensator, AffineC1RegionIsTheWholeWarpsPixels) {
    cv::RNG rng(23);
    const cv::Size sizes[] = {{320, 240}, {480, 270}, {61, 43}};
    for (cv::Size size : sizes) {
        cv::Mat src(size, CV_8UC1);
        rng.fill(src, cv::RNG::UNIFORM, 0, 256);
        const cv::Mat ones(size, CV_8UC1, cv::Scalar(255));
        for (int trial = 0; trial < 40; ++trial) {
            const double a = trial < 20 ? rng.uniform(-0.02, 0.02) : rng.uniform(-0.5, 0.5);
            const double cx = 0.5 * (size.width - 1), cy = 0.5 * (size.height - 1);
            const double tx = rng.uniform(-30.0, 30.0), ty = rng.uniform(-30.0, 30.0);
            const cv::Matx23d m(std::cos(a), -std::sin(a),
                                cx - std::cos(a) * cx + std::sin(a) * cy + tx, std::sin(a),
                                std::cos(a), cy - std::sin(a) * cx - std::cos(a) * cy + ty);
            cv::Mat expected, expected_cover;
            cv::warpAffine(src, expected, cv::Mat(m), size, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
            cv::warpAffine(ones, expected_cover, cv::Mat(m), size, cv::INTER_NEAREST,
                           cv::BORDER_CONSTANT);
            cv::Matx23d inv;
            cv::invertAffineTransform(m, inv);
            for (int k = 0; k < 6; ++k) {
                const int w = rng.uniform(1, size.width + 1), h = rng.uniform(1, size.height + 1);
                const cv::Rect r(rng.uniform(0, size.width - w + 1),
                                 rng.uniform(0, size.height - h + 1), w, h);
                cv::Mat got(r.size(), CV_8UC1), cover(r.size(), CV_8UC1);
                warp_affine_c1(src, got, inv, r.tl(), cv::BORDER_CONSTANT, cv::Scalar(0));
                coverage_c1(size, cover, inv, r.tl());
                ASSERT_EQ(cv::norm(expected(r), got, cv::NORM_INF), 0.0)
                    << size << " trial " << trial << " region " << r;
                ASSERT_EQ(cv::norm(expected_cover(r), cover, cv::NORM_INF), 0.0)
                    << size << " trial " << trial << " region " << r;
            }
        }
    }
}

// covers_region() says a region has no holes only where coverage_c1 finds
// none: maps of the ring's kind (small rotations, shifts around the
// half-pixel steps where the nearest source pixel changes) and large ones,
// regions along the edges and anywhere.
TEST(Compensator, CoversRegionOnlyWhereCoverageHasNoHoles) {
    cv::RNG rng(29);
    const cv::Size size(320, 240);
    int said_covered = 0, covered = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        const double a = trial % 2 ? rng.uniform(-0.01, 0.01) : rng.uniform(-0.2, 0.2);
        const double step = 0.5 * rng.uniform(-6, 7);  // half-pixel steps
        const double tx = trial % 3 ? step + rng.uniform(-0.002, 0.002) : rng.uniform(-20.0, 20.0);
        const double ty = trial % 5 ? -step + rng.uniform(-0.002, 0.002) : rng.uniform(-20.0, 20.0);
        const double cx = 0.5 * (size.width - 1), cy = 0.5 * (size.height - 1);
        const cv::Matx23d inv(std::cos(a), -std::sin(a),
                              cx - std::cos(a) * cx + std::sin(a) * cy + tx, std::sin(a),
                              std::cos(a), cy - std::sin(a) * cx - std::cos(a) * cy + ty);
        const int w = rng.uniform(1, 160), h = rng.uniform(1, 120);
        const int x = trial % 4 == 0   ? 0
                      : trial % 4 == 1 ? size.width - w
                                       : rng.uniform(0, size.width - w + 1);
        const int y = trial % 7 == 0 ? 1 : rng.uniform(0, size.height - h + 1);
        const cv::Rect r(x, y, w, h);
        cv::Mat cover(r.size(), CV_8UC1);
        coverage_c1(size, cover, inv, r.tl());
        const bool full = cv::countNonZero(cover) == r.area();
        covered += full;
        if (covers_region(size, inv, r)) {
            ++said_covered;
            ASSERT_TRUE(full) << "trial " << trial << " region " << r;
        }
    }
    // It finds most of them (it is meant to save the pass over the region).
    EXPECT_GT(said_covered, covered * 9 / 10);
}

// The analysis downscale (1080p -> 480x270 is x4) gives cv::resize's pixels.
TEST(Compensator, AreaDownscaleIsBitIdenticalToResize) {
    cv::RNG rng(3);
    for (int k : {3, 4, 5, 8}) {
        cv::Mat big(k * 27 + 4, k * 41 + 2, CV_8UC1);
        rng.fill(big, cv::RNG::UNIFORM, 0, 256);
        const cv::Mat src = big(cv::Rect(1, 2, k * 41, k * 27));
        const cv::Size size(41, 27);
        cv::Mat expected, got;
        cv::resize(src, expected, size, 0, 0, cv::INTER_AREA);
        ASSERT_TRUE(area_downscale(src, got, size));
        EXPECT_EQ(cv::norm(expected, got, cv::NORM_INF), 0.0) << "factor " << k;
    }
    cv::Mat src(48, 64, CV_8UC1, cv::Scalar(1)), dst;
    EXPECT_FALSE(area_downscale(src, dst, {32, 24}));  // x2: OpenCV's own SIMD path
    EXPECT_FALSE(area_downscale(src, dst, {30, 20}));  // not an integer factor
}
