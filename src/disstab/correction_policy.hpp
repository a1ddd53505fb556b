// Stage 4 of the core, the correction policy: from the planned path to the
// correction a frame gets, within the limits (max-shift, max-angle), and the
// border zoom that hides what the correction uncovers (border=crop,
// adaptive-zoom).
#pragma once

#include "disstab/config.hpp"
#include "disstab/frame_result.hpp"
#include "warp/zoom_policy.hpp"

namespace disstab {

class CorrectionPolicy {
public:
    explicit CorrectionPolicy(const StabilizerConfig& config) { configure(config); }

    /// Adopt new limits and border options (the border zoom restarts when
    /// they change what it does).
    void configure(const StabilizerConfig& config);

    /// The correction takes the frame from its raw path to the planned one,
    /// planned o raw^-1 (exactly the identity when the plan is the raw path),
    /// clamped by the limits; then the border zoom on top.
    void decide(FrameResult& r);

    /// transform-input=correction: the file's correction (in r.correction),
    /// clamped by the limits; the border zoom of this policy for a zoom
    /// border, the file's zoom otherwise.
    void replay(FrameResult& r, double file_zoom);

private:
    CorrectionLimits limits_;
    BorderKind border_ = BorderKind::Black;
    ZoomPolicy zoom_policy_;
};

}  // namespace disstab
