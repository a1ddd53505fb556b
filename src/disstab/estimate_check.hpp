// Stage between the motion source and the camera path (issue 12): which of
// the measured motions is the camera's, and how far it can be trusted.
// Every measurement of the motion source passes check() before the camera
// path accumulates it (it may be replaced, and its confidence is the one
// reported in the bus message and the transform file); once the camera path
// has advanced, correction_gain() says how much of the correction the frame
// gets (do no harm: eased to zero while the estimates cannot be trusted).
// Method-independent: it sees frames and MotionEstimate values only.
#pragma once

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/motion_estimate.hpp"

namespace disstab {

class EstimateCheck {
public:
    virtual ~EstimateCheck() = default;

    /// `e` was measured from `from` to `to` (analysis frames, one size) and
    /// is in the pixels of the full frame of size `full`. `consecutive`:
    /// the two frames follow each other (false: against a reference frame).
    virtual MotionEstimate check(const cv::Mat& from, const cv::Mat& to, MotionEstimate e,
                                 cv::Size full, bool consecutive) = 0;

    /// The share (0..1) of its correction the frame gets, from the
    /// confidence of its final estimate; once per analysed frame.
    virtual double correction_gain(const MotionEstimate& final_estimate) = 0;

    /// Adopt tuning values that need no restart.
    virtual void retune(const StabilizerConfig& config) = 0;

    /// Forget the history (discontinuity, reset).
    virtual void restart() = 0;
};

}  // namespace disstab
