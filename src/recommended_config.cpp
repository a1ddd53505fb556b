#include "disstab/recommended_config.hpp"

namespace disstab {

StabilizerConfig recommended_config() {
    StabilizerConfig config;
    config.smoother = SmootherKind::Planner;
    config.border.kind = BorderKind::Crop;
    config.border.crop_budget = 0.08;
    return config;
}

}  // namespace disstab
