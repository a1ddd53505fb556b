// Stage 2 of the core, the camera path: the motion of each analysed frame
// accumulated into the path of the camera since the path began, either frame
// to frame or against a reference frame (compensation=, and tripod).
#pragma once

#include <functional>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/frame_result.hpp"
#include "disstab/motion_estimate.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab {

/// The motion source's measurement between two analysis frames, in
/// full-resolution pixels.
using MotionMeter = std::function<MotionEstimate(const cv::Mat& from, const cv::Mat& to)>;

class CameraPath {
public:
    virtual ~CameraPath() = default;

    /// `curr` follows `prev` (analysis frames of one size): measure the
    /// motion and advance the path. Fills result.analysed, result.estimate
    /// (frame to frame, whatever was measured) and result.reanchored.
    virtual void advance(FrameResult& result, const cv::Mat& prev, const cv::Mat& curr,
                         const MotionMeter& measure) = 0;

    /// Every analysed frame, after advance() or as the first frame of a
    /// path: a path against a reference keeps `curr` as its reference when
    /// it has none or has just given one up, and sets result.reanchored.
    virtual void offer_reference(FrameResult& /*result*/, const cv::Mat& /*curr*/) {}

    /// The path restarts at the identity (discontinuity, reset).
    virtual void restart() { raw_ = {}; }

    /// Adopt tuning values that need no restart (confidence thresholds).
    virtual void retune(const StabilizerConfig& config) = 0;

    /// Replace the path (transform-file replay: the file's raw path).
    void set(const ZoomedTransform& raw) { raw_ = raw; }

    /// From the first frame of the path to the newest one.
    const ZoomedTransform& raw() const { return raw_; }

protected:
    ZoomedTransform raw_;
};

}  // namespace disstab
