// The factory (src/factory.cpp): each kind builds the stage it names,
// tripod is the reference path with a holding planner, and the look-ahead
// reaches the planner.

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "camera_path/camera_paths.hpp"
#include "disstab/factory.hpp"
#include "estimators/anisotropy_estimator.hpp"
#include "estimators/block_matching_estimator.hpp"
#include "estimators/harris_estimator.hpp"
#include "estimators/kmeans_flow_estimator.hpp"
#include "estimators/phase_correlation_estimator.hpp"
#include "plan/budget_clamp.hpp"
#include "plan/constrained_planner.hpp"
#include "plan/held_plan.hpp"
#include "plan/smoothed_plan.hpp"
#include "smoothing/kalman_smoother.hpp"
#include "smoothing/moving_average_smoother.hpp"
#include "smoothing/passthrough_smoother.hpp"
#include "warp/affine_compensator.hpp"

namespace disstab {
namespace {

template <typename T, typename P>
bool is(const std::unique_ptr<P>& p) {
    return dynamic_cast<const T*>(p.get()) != nullptr;
}

TEST(Factory, MethodKinds) {
    StabilizerConfig c;
    c.method = MethodKind::KMeans;
    EXPECT_TRUE(is<KMeansFlowEstimator>(make_estimator(c)));
    c.method = MethodKind::Block;
    EXPECT_TRUE(is<BlockMatchingEstimator>(make_estimator(c)));
    c.method = MethodKind::Phase;
    EXPECT_TRUE(is<PhaseCorrelationEstimator>(make_estimator(c)));
    c.method = MethodKind::Harris;
    EXPECT_TRUE(is<HarrisEstimator>(make_estimator(c)));
    c.method = MethodKind::Anisotropy;
    EXPECT_TRUE(is<AnisotropyEstimator>(make_estimator(c)));
    c.method = MethodKind(99);
    EXPECT_THROW(make_estimator(c), std::invalid_argument);
}

TEST(Factory, TranslationWrapsTheMethodAndZeroesTheAngle) {
    StabilizerConfig c;
    c.method = MethodKind::Phase;
    c.motion_model = MotionModel::Translation;
    auto e = make_estimator(c);
    EXPECT_FALSE(is<PhaseCorrelationEstimator>(e));  // the TranslationOnly wrapper
    cv::Mat a(120, 160, CV_8UC1), b;
    cv::randu(a, 0, 255);
    cv::warpAffine(a, b, cv::getRotationMatrix2D({80, 60}, 1.0, 1.0), a.size());
    EXPECT_EQ(e->estimate(a, b).motion.angle_rad, 0.0);
}

// kalman and moving-average come clamped into the crop budget
// (BudgetClamp); the planner holds it itself; none corrects nothing.
TEST(Factory, SmootherKindsAndTheirLookahead) {
    StabilizerConfig c;
    c.smoother = SmootherKind::Kalman;
    c.lookahead_frames = 7;
    auto k = make_smoother(c);
    ASSERT_TRUE(is<BudgetClamp>(k));
    EXPECT_NE(dynamic_cast<const KalmanSmoother*>(&static_cast<BudgetClamp&>(*k).inner()), nullptr);
    EXPECT_EQ(k->lookahead_frames(), 7);
    c.smoother = SmootherKind::MovingAverage;
    c.lookahead_frames = 0;  // at least 1: the deck's 3-frame boxcar
    auto m = make_smoother(c);
    ASSERT_TRUE(is<BudgetClamp>(m));
    EXPECT_NE(dynamic_cast<const MovingAverageSmoother*>(&static_cast<BudgetClamp&>(*m).inner()),
              nullptr);
    EXPECT_EQ(m->lookahead_frames(), 1);
    c.smoother = SmootherKind::Planner;
    c.lookahead_frames = 15;
    auto p = make_smoother(c);
    EXPECT_TRUE(is<ConstrainedPlanner>(p));
    EXPECT_EQ(p->lookahead_frames(), 15);
    c.smoother = SmootherKind::None;
    EXPECT_TRUE(is<PassthroughSmoother>(make_smoother(c)));
    c.smoother = SmootherKind(42);
    EXPECT_THROW(make_smoother(c), std::invalid_argument);
}

TEST(Factory, CameraPathAndPlanner) {
    StabilizerConfig c;
    Stages s = make_stages(c);
    EXPECT_TRUE(is<FrameToFramePath>(s.camera_path));
    EXPECT_TRUE(is<SmoothedPlan>(s.planner));
    EXPECT_TRUE(is<AffineCompensator>(s.compensator));
    c.compensation = CompensationKind::Reference;
    EXPECT_TRUE(is<ReferencePath>(make_camera_path(c)));
    c.lookahead_frames = 9;
    EXPECT_EQ(make_planner(c)->lookahead_frames(), 9);
    // tripod: measured against a reference, held, whatever the smoother says
    StabilizerConfig t;
    t.tripod = true;
    t.lookahead_frames = 9;
    Stages ts = make_stages(t);
    EXPECT_TRUE(is<ReferencePath>(ts.camera_path));
    EXPECT_TRUE(is<HeldPlan>(ts.planner));
    EXPECT_EQ(ts.planner->lookahead_frames(), 0);
}

}  // namespace
}  // namespace disstab
