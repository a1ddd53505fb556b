// needs_rebuild (src/config.cpp): what changes the meaning or the shape of
// the path rebuilds; tuning values do not.

#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "disstab/config.hpp"

namespace disstab {
namespace {

using Change = std::function<void(StabilizerConfig&)>;

TEST(NeedsRebuild, SameConfigurationDoesNot) {
    EXPECT_FALSE(needs_rebuild(StabilizerConfig{}, StabilizerConfig{}));
}

TEST(NeedsRebuild, StructuralChangesDo) {
    const std::vector<Change> changes = {
        [](StabilizerConfig& c) { c.method = MethodKind::Block; },
        [](StabilizerConfig& c) { c.smoother = SmootherKind::MovingAverage; },
        [](StabilizerConfig& c) { c.compensation = CompensationKind::Reference; },
        [](StabilizerConfig& c) { c.analysis_scale = 0.25; },
        [](StabilizerConfig& c) { c.analysis_max_px = 640; },
        [](StabilizerConfig& c) { c.lookahead_frames = 3; },
        [](StabilizerConfig& c) { c.kmeans.flow = DenseFlowKind::DIS; },
        [](StabilizerConfig& c) { c.min_analysis_px = 64; },
        [](StabilizerConfig& c) { c.motion_model = MotionModel::Similarity; },
        [](StabilizerConfig& c) { c.tripod = true; },
        [](StabilizerConfig& c) { c.transform_input = "in.trf"; },
        [](StabilizerConfig& c) { c.transform_input_mode = TransformInputMode::Resmooth; },
    };
    for (std::size_t i = 0; i < changes.size(); ++i) {
        StabilizerConfig b;
        changes[i](b);
        EXPECT_TRUE(needs_rebuild(StabilizerConfig{}, b)) << "change " << i;
        EXPECT_TRUE(needs_rebuild(b, StabilizerConfig{})) << "change " << i << " back";
    }
}

TEST(NeedsRebuild, TuningDoesNot) {
    const std::vector<Change> changes = {
        [](StabilizerConfig& c) { c.kalman.process_noise = 0.01; },
        [](StabilizerConfig& c) { c.kalman.measurement_noise = 16.0; },
        [](StabilizerConfig& c) { c.limits.max_shift_x_px = 10.0; },
        [](StabilizerConfig& c) { c.limits.max_angle_deg = 2.0; },
        [](StabilizerConfig& c) { c.border.kind = BorderKind::Crop; },
        [](StabilizerConfig& c) { c.threads = 3; },
        [](StabilizerConfig& c) { c.min_confidence = 0.4; },
        [](StabilizerConfig& c) { c.reference.max_angle_deg = 3.0; },
        [](StabilizerConfig& c) { c.transform_output = "out.trf"; },
    };
    for (std::size_t i = 0; i < changes.size(); ++i) {
        StabilizerConfig b;
        changes[i](b);
        EXPECT_FALSE(needs_rebuild(StabilizerConfig{}, b)) << "change " << i;
    }
}

}  // namespace
}  // namespace disstab
