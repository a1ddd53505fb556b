// Do no harm (issue 12): while the estimates cannot be trusted, the
// correction eases to zero (the output becomes the input, which is never
// shakier than itself) and comes back as smoothly once they can. A hard
// switch would itself be a jump in the picture.
#pragma once

#include "disstab/config.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab {

class CorrectionEasing {
public:
    explicit CorrectionEasing(const CorrectionEasingOptions& options = {})
        : options_(options), mean_(options.high) {}

    /// The gain (0..1) for the frame whose combined confidence is given.
    double next(double confidence);
    void reset();
    /// New options; the running mean and the gain stay.
    void retune(const CorrectionEasingOptions& options) { options_ = options; }

private:
    CorrectionEasingOptions options_;
    /// Starts just trusting: the first frames are not eased in, and a path
    /// that starts untrusted (weak texture) eases out from its first frames.
    double mean_ = 1.0;
    double gain_ = 1.0;
};

/// `t` scaled towards the identity: gain 1 is t, 0 the identity.
RigidTransform eased(const RigidTransform& t, double gain);

}  // namespace disstab
