#include "disstab/config.hpp"

namespace disstab {

bool needs_rebuild(const StabilizerConfig& a, const StabilizerConfig& b) {
    // Kalman noise retunes a running filter; everything else changes what the
    // trajectory means (method, resolution of the analysis) or its shape.
    return a.method != b.method || a.smoother != b.smoother || a.compensation != b.compensation ||
           a.analysis_scale != b.analysis_scale || a.analysis_max_px != b.analysis_max_px ||
           a.lookahead_frames != b.lookahead_frames || a.kmeans.flow != b.kmeans.flow ||
           a.min_analysis_px != b.min_analysis_px ||
           // what is measured, and where the path comes from
           a.motion_model != b.motion_model || a.tripod != b.tripod ||
           a.transform_input != b.transform_input ||
           a.transform_input_mode != b.transform_input_mode;
}

}  // namespace disstab
