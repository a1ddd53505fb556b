// Every estimator against synthetic ground truth, one parameterized suite
// over (method, sequence, tolerance): the frame-pair cases of
// estimator_cases.hpp, the shaky sequences, and what every method must do
// alike (identical frames, flat frames, noise, tiny frames, determinism).
// What only one method does is tested in that method's own file.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "estimator_cases.hpp"
#include "estimators/anisotropy_estimator.hpp"
#include "estimators/block_matching_estimator.hpp"
#include "estimators/harris_estimator.hpp"
#include "estimators/kmeans_flow_estimator.hpp"
#include "estimators/phase_correlation_estimator.hpp"

using namespace disstab;
using namespace disstab::test;

namespace {

// ---------------------------------------------------------------------------
// Frame pairs: a Case and the tolerances it is held to.

struct PairCase {
    StabilizerConfig config;
    Case motion;
    double tolerance_px = 0;
    double tolerance_deg = 0;
    double min_confidence = 0;
};

void PrintTo(const PairCase& c, std::ostream* os) {
    *os << "motion {" << c.motion.motion.dx_px << ", " << c.motion.motion.dy_px << " px, "
        << deg_from_rad(c.motion.motion.angle_rad) << " deg}"
        << (c.motion.with_object ? " + object" : "") << ", within " << c.tolerance_px << " px, "
        << c.tolerance_deg << " deg, confidence > " << c.min_confidence;
}

// `cases` of one method, each with the tolerances `rule` gives it.
template <typename Rule>
std::vector<PairCase> pair_cases(const StabilizerConfig& config, const std::vector<Case>& cases,
                                 Rule rule) {
    std::vector<PairCase> out;
    for (const Case& tc : cases) {
        PairCase c;
        c.config = config;
        c.motion = tc;
        rule(tc, c);
        out.push_back(c);
    }
    return out;
}

StabilizerConfig kmeans_with(DenseFlowKind flow) {
    StabilizerConfig c = estimation_only(MethodKind::KMeans);
    c.kmeans.flow = flow;
    return c;
}

std::vector<PairCase> kmeans_pairs(DenseFlowKind flow) {
    return pair_cases(kmeans_with(flow),
                      concat({translation_cases(),
                              rotation_cases(),
                              {opposite_rotation_case()},
                              moving_object_cases()}),
                      [](const Case& tc, PairCase& c) {
                          c.tolerance_px = 0.1;
                          c.tolerance_deg = 0.05;
                          c.min_confidence = tc.with_object ? 0.5 : 0.8;
                      });
}

std::vector<PairCase> block_pairs() {
    return pair_cases(estimation_only(MethodKind::Block),
                      concat({translation_cases(),
                              rotation_cases(),
                              {opposite_rotation_case()},
                              // 28 px at full resolution: 14 of the 15 px search range.
                              {Case{{28.0, -10.0, 0.0}, false}},
                              moving_object_cases()}),
                      [](const Case& tc, PairCase& c) {
                          c.tolerance_px = tc.with_object ? 0.2 : 0.15;
                          c.tolerance_deg = 0.1;
                          c.min_confidence = tc.with_object ? 0.5 : 0.8;
                      });
}

std::vector<PairCase> phase_pairs() {
    return pair_cases(estimation_only(MethodKind::Phase),
                      concat({translation_cases(),
                              rotation_cases(),
                              {opposite_rotation_case()},
                              // A quarter of a tile: the re-centred second pass keeps it precise.
                              {Case{{40.0, -6.0, 0.0}, false}},
                              moving_object_cases()}),
                      [](const Case& tc, PairCase& c) {
                          c.tolerance_px = tc.with_object ? 0.3 : 0.15;
                          // 0.1 deg, 0.15 where the rotation comes with a
                          // translation or the moving object is in view.
                          const bool translated = tc.motion.dx_px != 0.0 || tc.motion.dy_px != 0.0;
                          c.tolerance_deg =
                              tc.with_object || (tc.motion.angle_rad != 0.0 && translated) ? 0.15
                                                                                           : 0.1;
                          c.min_confidence = tc.with_object ? 0.5 : 0.8;
                      });
}

std::vector<PairCase> harris_pairs() {
    return pair_cases(estimation_only(MethodKind::Harris),
                      concat({translation_cases(), rotation_cases(), moving_object_cases()}),
                      [](const Case& tc, PairCase& c) {
                          c.tolerance_px = tc.with_object ? 0.2 : 0.15;
                          c.tolerance_deg = 0.1;
                          c.min_confidence = tc.with_object ? 0.5 : 0.7;
                      });
}

std::vector<PairCase> anisotropy_pairs() {
    return pair_cases(estimation_only(MethodKind::Anisotropy),
                      concat({translation_cases(), rotation_cases(), moving_object_cases()}),
                      [](const Case& tc, PairCase& c) {
                          c.tolerance_px = 0.2;
                          c.tolerance_deg = 0.1;
                          c.min_confidence = tc.with_object ? 0.5 : 0.7;
                      });
}

}  // namespace

class EstimatorRecoversMotion : public ::testing::TestWithParam<PairCase> {};

TEST_P(EstimatorRecoversMotion, WithinTolerance) {
    const PairCase& c = GetParam();
    CaseResult run;
    ASSERT_NO_FATAL_FAILURE(run_case(c.motion, c.config, run));
    const RigidTransform& truth = run.truth;
    const MotionEstimate& e = run.estimate;
    ASSERT_TRUE(e.ok);
    expect_motion_near(e, truth, c.tolerance_px, c.tolerance_deg);
    EXPECT_GT(e.confidence, c.min_confidence);
    print_errors(e, truth);
}

// The instantiation names are the methods: meson runs each as its own test
// (--gtest_filter=Method/*), so that they run in parallel.
INSTANTIATE_TEST_SUITE_P(KMeans, EstimatorRecoversMotion,
                         ::testing::ValuesIn(kmeans_pairs(DenseFlowKind::Farneback)));
// flow=dis-fine (DIS down to pyramid level 1) meets the same tolerances.
INSTANTIATE_TEST_SUITE_P(KMeansDisFine, EstimatorRecoversMotion,
                         ::testing::ValuesIn(kmeans_pairs(DenseFlowKind::DISFine)));
// flow=dis-sparse (dis-fine's search, the flow at the grid points only): the same.
INSTANTIATE_TEST_SUITE_P(KMeansDisSparse, EstimatorRecoversMotion,
                         ::testing::ValuesIn(kmeans_pairs(DenseFlowKind::DISSparse)));
INSTANTIATE_TEST_SUITE_P(Block, EstimatorRecoversMotion, ::testing::ValuesIn(block_pairs()));
INSTANTIATE_TEST_SUITE_P(Phase, EstimatorRecoversMotion, ::testing::ValuesIn(phase_pairs()));
INSTANTIATE_TEST_SUITE_P(Harris, EstimatorRecoversMotion, ::testing::ValuesIn(harris_pairs()));
INSTANTIATE_TEST_SUITE_P(Anisotropy, EstimatorRecoversMotion,
                         ::testing::ValuesIn(anisotropy_pairs()));

// ---------------------------------------------------------------------------
// Shaky sequences: every frame pair of a 16-frame sequence with moving
// objects, through the Stabilizer, every pair estimated, the RMS error
// within the tolerance.

namespace {

struct SequenceCase {
    StabilizerConfig config;
    std::vector<synth::MovingObject> objects;
    double max_rms_px = 0;
    double max_rms_deg = 0;
};

void PrintTo(const SequenceCase& c, std::ostream* os) {
    *os << c.objects.size() << " objects, RMS within " << c.max_rms_px << " px, " << c.max_rms_deg
        << " deg";
}

// Two objects moving against a 4 px, 0.6 deg shake: every method within
// the same 0.1 px and 0.02 deg RMS. (harris and anisotropy had this test;
// the others met it when it became one suite: kmeans 0.027 px, 0.0035 deg,
// dis-fine 0.026 px, 0.0035 deg, block 0.052 px, 0.0080 deg, phase
// 0.051 px, 0.0163 deg.)
SequenceCase two_objects_case(const StabilizerConfig& config) {
    return SequenceCase{config, two_objects(), 0.1, 0.02};
}

}  // namespace

class EstimatorFollowsShakySequence : public ::testing::TestWithParam<SequenceCase> {};

TEST_P(EstimatorFollowsShakySequence, WithinTolerance) {
    const SequenceCase& c = GetParam();
    const SequenceError err = shaky_sequence_error(c.config, c.objects, true);
    std::printf("[ errors   ] RMS %.3f px, %.4f deg\n", err.rms_px, err.rms_deg);
    EXPECT_LT(err.rms_px, c.max_rms_px);
    EXPECT_LT(err.rms_deg, c.max_rms_deg);
}

INSTANTIATE_TEST_SUITE_P(KMeans, EstimatorFollowsShakySequence,
                         ::testing::Values(two_objects_case(estimation_only(MethodKind::KMeans))));
INSTANTIATE_TEST_SUITE_P(KMeansDisFine, EstimatorFollowsShakySequence,
                         ::testing::Values(two_objects_case(kmeans_with(DenseFlowKind::DISFine))));
INSTANTIATE_TEST_SUITE_P(
    KMeansDisSparse, EstimatorFollowsShakySequence,
    ::testing::Values(two_objects_case(kmeans_with(DenseFlowKind::DISSparse))));
INSTANTIATE_TEST_SUITE_P(Block, EstimatorFollowsShakySequence,
                         ::testing::Values(two_objects_case(estimation_only(MethodKind::Block))));
INSTANTIATE_TEST_SUITE_P(Phase, EstimatorFollowsShakySequence,
                         ::testing::Values(two_objects_case(estimation_only(MethodKind::Phase))));
INSTANTIATE_TEST_SUITE_P(Harris, EstimatorFollowsShakySequence,
                         ::testing::Values(two_objects_case(estimation_only(MethodKind::Harris))));
INSTANTIATE_TEST_SUITE_P(
    Anisotropy, EstimatorFollowsShakySequence,
    ::testing::Values(two_objects_case(estimation_only(MethodKind::Anisotropy))));

// ---------------------------------------------------------------------------
// What every method must do alike, each with its own tolerances.

namespace {

struct ContractCase {
    MethodKind method;
    /// Identical frames: the motion within these of zero, and at least this
    /// confident (< 0: not checked).
    double identical_px = 0;
    double identical_rad = 0;
    double identical_min_confidence = 0;
    /// Unrelated noise frames: less confident than this.
    double noise_max_confidence = 0;
};

void PrintTo(const ContractCase& c, std::ostream* os) {
    *os << "method " << int(c.method);
}

std::unique_ptr<MotionEstimator> make(MethodKind method) {
    switch (method) {
        case MethodKind::KMeans:
            return std::make_unique<KMeansFlowEstimator>(KMeansFlowOptions{});
        case MethodKind::Block:
            return std::make_unique<BlockMatchingEstimator>(BlockMatchingOptions{});
        case MethodKind::Phase:
            return std::make_unique<PhaseCorrelationEstimator>(PhaseCorrelationOptions{});
        case MethodKind::Harris:
            return std::make_unique<HarrisEstimator>(HarrisOptions{});
        case MethodKind::Anisotropy:
            return std::make_unique<AnisotropyEstimator>(AnisotropyOptions{});
    }
    return nullptr;
}

void expect_same(const MotionEstimate& a, const MotionEstimate& b) {
    EXPECT_EQ(a.ok, b.ok);
    expect_same_motion(a, b);
    EXPECT_EQ(a.confidence, b.confidence);
    EXPECT_EQ(a.support, b.support);
    EXPECT_EQ(a.clusters, b.clusters);
}

}  // namespace

class EstimatorContract : public ::testing::TestWithParam<ContractCase> {};

TEST_P(EstimatorContract, IdenticalFramesGiveZeroMotion) {
    const ContractCase& c = GetParam();
    const cv::Mat f = synth::textured_image({320, 240}, 5);
    const auto est = make(c.method);
    const MotionEstimate e = est->estimate(f, f);
    ASSERT_TRUE(e.ok);
    EXPECT_NEAR(e.motion.dx_px, 0, c.identical_px);
    EXPECT_NEAR(e.motion.dy_px, 0, c.identical_px);
    EXPECT_NEAR(e.motion.angle_rad, 0, c.identical_rad);
    if (c.identical_min_confidence >= 0) {
        EXPECT_GT(e.confidence, c.identical_min_confidence);
    }
}

TEST_P(EstimatorContract, FlatFramesGiveNoEstimate) {
    const auto est = make(GetParam().method);
    expect_flat_frames_give_no_estimate(*est);
}

TEST_P(EstimatorContract, NoiseGivesFiniteLowConfidence) {
    const auto est = make(GetParam().method);
    const MotionEstimate e = estimate_noise(*est);
    EXPECT_TRUE(finite(e.motion));
    EXPECT_LT(e.confidence, GetParam().noise_max_confidence);
}

TEST_P(EstimatorContract, TinyFramesGiveNoEstimate) {
    const auto est = make(GetParam().method);
    const cv::Mat f = synth::textured_image({12, 10}, 5);
    EXPECT_FALSE(est->estimate(f, f).ok);
}

// Two estimators, the same one twice, and after reset(): the same estimate
// to the bit (nothing carried between calls changes a result).
TEST_P(EstimatorContract, Deterministic) {
    const auto [a, b] = determinism_pair();
    const auto e1 = make(GetParam().method), e2 = make(GetParam().method);
    const MotionEstimate m1 = e1->estimate(a, b);
    {
        SCOPED_TRACE("two fresh estimators");
        expect_same(m1, e2->estimate(a, b));
    }
    // A second pair may depend on the first (kmeans' DIS starts from the
    // previous flow); after reset() nothing of it is left.
    e1->estimate(b, a);
    e1->reset();
    SCOPED_TRACE("after reset()");
    expect_same(m1, e1->estimate(a, b));
}

// Identical frames are not exactly zero motion for block, harris and
// anisotropy: the parabola through the costs of an asymmetric patch or block
// is off-centre even at zero shift (a block's MSE at -1 and +1 differ by its
// boundary terms: a few thousandths of a pixel; the SSD of an 11x11 or 15x15
// patch ~0.02 px per corner, which the fit averages over the corners).
INSTANTIATE_TEST_SUITE_P(KMeans, EstimatorContract,
                         ::testing::Values(ContractCase{MethodKind::KMeans, 1e-3, 1e-5, -1, 0.5}));
INSTANTIATE_TEST_SUITE_P(Block, EstimatorContract,
                         ::testing::Values(ContractCase{MethodKind::Block, 5e-3, 1e-4, 0.9, 0.3}));
INSTANTIATE_TEST_SUITE_P(Phase, EstimatorContract,
                         ::testing::Values(ContractCase{MethodKind::Phase, 1e-3, 1e-5, 0.9, 0.3}));
INSTANTIATE_TEST_SUITE_P(Harris, EstimatorContract,
                         ::testing::Values(ContractCase{MethodKind::Harris, 0.01,
                                                        rad_from_deg(0.005), 0.9, 0.5}));
INSTANTIATE_TEST_SUITE_P(Anisotropy, EstimatorContract,
                         ::testing::Values(ContractCase{MethodKind::Anisotropy, 0.01,
                                                        rad_from_deg(0.005), 0.9, 0.5}));
