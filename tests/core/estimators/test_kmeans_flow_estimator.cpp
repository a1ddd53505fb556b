// method=kmeans: what only the clustered dense flow does (its ground-truth
// cases and what every method does alike: test_estimators.cpp).
#include <cstdio>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "../hard_scene_frames.hpp"
#include "disstab/stabilizer.hpp"
#include "estimator_cases.hpp"
#include "estimators/kmeans_flow_estimator.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;
using namespace disstab::test;

// Two unrelated noise frames: a dense flow is smooth by construction, so a
// rigid motion "agrees" with 17-28% of its vectors by chance, which used to
// pass the stabilizer's trust threshold and let the picture wander. After
// the aligned frames are compared, nothing there is trusted.
TEST(KMeansFlow, UnrelatedNoiseFramesAreNotTrusted) {
    const double trusted = StabilizerConfig{}.min_confidence;
    for (const DenseFlowKind flow :
         {DenseFlowKind::Farneback, DenseFlowKind::DIS, DenseFlowKind::DISFine}) {
        KMeansFlowOptions o;
        o.flow = flow;
        KMeansFlowEstimator est(o);
        for (int seed = 1; seed <= 5; ++seed) {
            cv::Mat a(240, 320, CV_8UC1), b(240, 320, CV_8UC1);
            cv::RNG rng(seed);
            rng.fill(a, cv::RNG::UNIFORM, 0, 256);
            rng.fill(b, cv::RNG::UNIFORM, 0, 256);
            const MotionEstimate e = est.estimate(a, b);
            EXPECT_TRUE(finite(e.motion));
            EXPECT_LT(e.confidence, trusted) << "flow " << int(flow) << ", seed " << seed;
        }
    }
}

// The same check keeps real content trusted: a textured scene, with and
// without a moving object covering 20% of the frame, stays confident.
TEST(KMeansFlow, AlignedCheckKeepsBusyContentTrusted) {
    const synth::SyntheticScene plain = scene_with(false), busy = scene_with(true);
    const RigidTransform pose0{}, pose1{3.0, -2.0, rad_from_deg(0.4)};
    for (const auto* scene : {&plain, &busy}) {
        const MotionEstimate e =
            estimate_pair(*scene, pose0, pose1, estimation_only(MethodKind::KMeans));
        ASSERT_TRUE(e.ok);
        EXPECT_GT(e.confidence, 0.5);
    }
}

namespace {

// RMS translation error over a shaky sequence with objects, for one
// aggregation rule.
double sequence_error(FlowAggregation aggregation,
                      const std::vector<synth::MovingObject>& objects) {
    StabilizerConfig config = estimation_only(MethodKind::KMeans);
    config.kmeans.aggregation = aggregation;
    return shaky_sequence_error(config, objects, false).rms_px;
}

}  // namespace

// The acceptance rule: the clustering must never lose to the plain
// median of the flow on a sequence with independently moving objects.
TEST(KMeansFlow, AtLeastAsAccurateAsTheMedianWithMovingObjects) {
    const std::vector<std::vector<synth::MovingObject>> sequences = {
        {{cv::Rect2d(220, 110, 190, 180), cv::Point2d(-7, 3), 77}},
        two_objects(),
    };
    for (const auto& objects : sequences) {
        const double kmeans = sequence_error(FlowAggregation::LargestCluster, objects);
        const double median = sequence_error(FlowAggregation::Median, objects);
        const double lsq = sequence_error(FlowAggregation::LeastSquaresAll, objects);
        EXPECT_LE(kmeans, median + 0.01) << "kmeans " << kmeans << " median " << median;
        EXPECT_LT(kmeans, 0.1);
        EXPECT_GT(lsq, kmeans);  // the moving objects do bias a plain fit
    }
}

namespace {

double large_object_error(DenseFlowKind flow) {
    StabilizerConfig config = estimation_only(MethodKind::KMeans);
    config.kmeans.flow = flow;
    // 35% of the 480x360 frame, 3 px/frame against the camera's shake.
    return shaky_sequence_error(config, {{cv::Rect2d(110, 75, 270, 225), cv::Point2d(3, -1), 8}},
                                false)
        .rms_px;
}

}  // namespace

// Why flow=dis-fine exists: with an object over a third of the frame the
// coarser DIS (finest level 2) mixes the object into the background, while
// DIS down to level 1 is at least as accurate as Farneback (when written:
// dis-fine 0.73, Farneback 1.79, dis 2.43 px RMS on this hard sequence).
TEST(KMeansFlow, DisFineAsAccurateAsFarnebackWithALargeObject) {
    const double farneback = large_object_error(DenseFlowKind::Farneback);
    const double dis_fine = large_object_error(DenseFlowKind::DISFine);
    const double dis = large_object_error(DenseFlowKind::DIS);
    std::printf("35%% object, RMS px: farneback %.3f, dis-fine %.3f, dis %.3f\n", farneback,
                dis_fine, dis);
    EXPECT_LE(dis_fine, farneback + 0.05);
    EXPECT_LT(dis_fine, dis);
}

namespace {

// The weak-texture scene of issue 12 (contrast 0.15, sensor noise 2 grey
// levels, 3 px shake) through kmeans.
WeakTextureRun weak_texture_run(double contrast, double noise_grey) {
    KMeansFlowEstimator est{KMeansFlowOptions{}};
    return test::weak_texture_run(est, contrast, noise_grey);
}

}  // namespace

// A plain wall, sky or snow: the texture is a sixth of the usual contrast
// under 2 grey levels of noise, and passes the fixed texture gate nowhere
// (no estimate in any frame: 4.0 px RMS, the shake itself). Gated against
// the frame's own noise it is measured to under 0.1 px (0.06 when written).
TEST(KMeansFlow, WeakTextureIsMeasuredAgainstItsNoise) {
    const WeakTextureRun r = weak_texture_run(0.15, 2.0);
    std::printf("weak texture: %.3f px RMS, %d of %d pairs estimated\n", r.rms_px, r.estimated,
                r.pairs);
    EXPECT_EQ(r.estimated, r.pairs);
    EXPECT_LT(r.rms_px, 0.15);
}

// ...but noise is not texture: a plain frame under the same noise, or four
// times as much, gives no estimate in any frame (a noise frame's largest
// eigenvalue is 0.4 sigma^2, the weak frame's gate 1.0 sigma^2).
TEST(KMeansFlow, NoiseAloneIsNotTexture) {
    for (double noise : {2.0, 8.0}) {
        const WeakTextureRun r = weak_texture_run(0.0, noise);
        EXPECT_EQ(r.estimated, 0) << "noise " << noise;
    }
}
