#include "disstab/factory.hpp"

#include <algorithm>
#include <stdexcept>

#include "camera_path/camera_paths.hpp"
#include "estimators/anisotropy_estimator.hpp"
#include "estimators/block_matching_estimator.hpp"
#include "estimators/harris_estimator.hpp"
#include "estimators/kmeans_flow_estimator.hpp"
#include "estimators/phase_correlation_estimator.hpp"
#include "plan/budget_clamp.hpp"
#include "plan/causal_gimbal.hpp"
#include "plan/constrained_planner.hpp"
#include "plan/held_plan.hpp"
#include "plan/smoothed_plan.hpp"
#include "plan/zoom_smoother.hpp"
#include "smoothing/kalman_smoother.hpp"
#include "smoothing/moving_average_smoother.hpp"
#include "smoothing/passthrough_smoother.hpp"
#include "trust/border_and_consistency_check.hpp"
#include "warp/affine_compensator.hpp"

namespace disstab {

namespace {

// motion-model=translation: the method fits its own model (rigid, or
// harris's similarity) and only the translation at the frame centre is
// reported, the angle exactly 0 and the scale exactly 1. Fitting a
// translation alone would measure the mean flow of the features, i.e. under
// a roll the motion of their centroid, not of the frame centre: with the
// texture all below the horizon a 1.2 degree roll read as a 2.5 px sideways
// shift (tests/core/test_motion_model.cpp), and the rotation's residuals
// failed the inlier tests, so confidence fell to the threshold.
class TranslationOnly final : public MotionEstimator {
public:
    explicit TranslationOnly(std::unique_ptr<MotionEstimator> inner) : inner_(std::move(inner)) {}

    MotionEstimate estimate(const cv::Mat& prev_grey, const cv::Mat& curr_grey) override {
        MotionEstimate e = inner_->estimate(prev_grey, curr_grey);
        e.motion.angle_rad = 0.0;
        e.scale = 1.0;
        return e;
    }

    void reset() override { inner_->reset(); }

private:
    std::unique_ptr<MotionEstimator> inner_;
};

// The method as its options say, with harris reporting its zoom under
// motion-model=similarity (the other methods have no zoom fit: rigid).
std::unique_ptr<MotionEstimator> make_method(const StabilizerConfig& config) {
    switch (config.method) {
        case MethodKind::KMeans:
            return std::make_unique<KMeansFlowEstimator>(config.kmeans);
        case MethodKind::Block:
            return std::make_unique<BlockMatchingEstimator>(config.block);
        case MethodKind::Phase:
            return std::make_unique<PhaseCorrelationEstimator>(config.phase);
        case MethodKind::Harris: {
            HarrisOptions o = config.harris;
            o.report_scale = o.report_scale || config.motion_model == MotionModel::Similarity;
            return std::make_unique<HarrisEstimator>(o);
        }
        case MethodKind::Anisotropy:
            return std::make_unique<AnisotropyEstimator>(config.anisotropy);
    }
    throw std::invalid_argument("unknown motion estimation method");
}

}  // namespace

std::unique_ptr<MotionEstimator> make_estimator(const StabilizerConfig& config) {
    std::unique_ptr<MotionEstimator> method = make_method(config);
    if (config.motion_model == MotionModel::Translation)
        return std::make_unique<TranslationOnly>(std::move(method));
    return method;
}

namespace {

std::unique_ptr<TrajectorySmoother> make_unbudgeted(const StabilizerConfig& config) {
    switch (config.smoother) {
        case SmootherKind::Kalman:
            return std::make_unique<KalmanSmoother>(config.kalman,
                                                    std::max(0, config.lookahead_frames));
        case SmootherKind::None:
            return std::make_unique<PassthroughSmoother>();
        case SmootherKind::MovingAverage:
            return std::make_unique<MovingAverageSmoother>(std::max(1, config.lookahead_frames));
        case SmootherKind::Planner:
            break;
    }
    throw std::invalid_argument("unknown trajectory smoother");
}

}  // namespace

// The planner holds the crop budget itself; kalman and moving-average are
// clamped into it (plan/budget_clamp.hpp); none corrects nothing.
std::unique_ptr<TrajectorySmoother> make_smoother(const StabilizerConfig& config) {
    // Below 10 frames of look-ahead the gimbal, its averages seeing the
    // look-ahead too, is steadier than the window plan on every generated
    // profile but pan (at 5 frames: handheld-walk 0.63 against 1.39 px true
    // jitter, strong-shake 2.89 against 4.92; pan 2.42 against 0.88), and
    // steadier than the causal gimbal on all of them (docs/smoothing.md).
    constexpr int kWindowPlanFromLookahead = 10;
    if (config.smoother == SmootherKind::Planner &&
        config.lookahead_frames < kWindowPlanFromLookahead)
        return std::make_unique<CausalGimbal>(config.planner, config.border.crop_budget,
                                              std::max(0, config.lookahead_frames));
    if (config.smoother == SmootherKind::Planner)
        return std::make_unique<ConstrainedPlanner>(config.planner, config.border.crop_budget,
                                                    std::max(0, config.lookahead_frames));
    std::unique_ptr<TrajectorySmoother> smoother = make_unbudgeted(config);
    // Wrapped even with no budget (a no-op then), so that a budget set in
    // PLAYING applies at once (retune).
    if (config.smoother != SmootherKind::None)
        return std::make_unique<BudgetClamp>(std::move(smoother), config.border.crop_budget);
    return smoother;
}

std::unique_ptr<EstimateCheck> make_estimate_check(const StabilizerConfig& config) {
    return std::make_unique<BorderAndConsistencyCheck>(config);
}

// Tripod measures its path with the reference machinery and holds it.
std::unique_ptr<CameraPath> make_camera_path(const StabilizerConfig& config) {
    if (config.compensation == CompensationKind::Reference || config.tripod)
        return std::make_unique<ReferencePath>(config);
    return std::make_unique<FrameToFramePath>(config);
}

std::unique_ptr<PathPlanner> make_planner(const StabilizerConfig& config) {
    if (config.tripod) return std::make_unique<HeldPlan>();
    std::unique_ptr<ZoomSmoother> zoom;
    if (config.motion_model == MotionModel::Similarity)
        zoom = std::make_unique<ZoomSmoother>(make_smoother(config));
    return std::make_unique<SmoothedPlan>(make_smoother(config), std::move(zoom));
}

std::unique_ptr<Compensator> make_compensator(const StabilizerConfig& /*config*/) {
    return std::make_unique<AffineCompensator>();
}

Stages make_stages(const StabilizerConfig& config) {
    Stages s;
    s.estimator = make_estimator(config);
    s.check = make_estimate_check(config);
    s.camera_path = make_camera_path(config);
    s.planner = make_planner(config);
    s.compensator = make_compensator(config);
    return s;
}

}  // namespace disstab
