// The two camera paths (src/disstab/camera_path.hpp).
#pragma once

#include "disstab/camera_path.hpp"

namespace disstab {

/// Frame to frame: the path accumulates every estimate and so every error,
/// a random walk.
class FrameToFramePath final : public CameraPath {
public:
    explicit FrameToFramePath(const StabilizerConfig& config) { retune(config); }
    void advance(FrameResult& result, const cv::Mat& prev, const cv::Mat& curr,
                 const MotionMeter& measure) override;
    void retune(const StabilizerConfig& config) override {
        min_confidence_ = config.min_confidence;
    }

private:
    double min_confidence_ = 0.0;
};

/// Against a reference frame (compensation=reference, tripod): the error of
/// frame n is that of one estimate, until the reference is lost (too far,
/// too weak) and the current frame, reached frame to frame once, becomes the
/// new reference.
class ReferencePath final : public CameraPath {
public:
    explicit ReferencePath(const StabilizerConfig& config) { retune(config); }
    void advance(FrameResult& result, const cv::Mat& prev, const cv::Mat& curr,
                 const MotionMeter& measure) override;
    void offer_reference(FrameResult& result, const cv::Mat& curr) override;
    void restart() override;
    void retune(const StabilizerConfig& config) override;

private:
    ReferenceOptions options_;
    double min_confidence_ = 0.0;
    cv::Mat reference_;               ///< the reference's analysis frame
    ZoomedTransform reference_path_;  ///< raw path of the reference frame
    bool have_reference_ = false;
};

/// An untrusted estimate (scene cut, flash, motion out of reach) becomes "no
/// motion": the path holds, so the picture does not swing by a bogus jump;
/// the confidence is kept for the application to see.
void trust_or_hold(MotionEstimate& e, double min_confidence);

}  // namespace disstab
