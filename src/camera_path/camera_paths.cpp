#include "camera_path/camera_paths.hpp"

#include <algorithm>
#include <cmath>

namespace disstab {

void trust_or_hold(MotionEstimate& e, double min_confidence) {
    if (e.ok && e.confidence >= min_confidence) return;
    e.ok = false;
    e.motion = {};
    e.scale = 1.0;
}

namespace {

// One frame-to-frame step: the path moves by the (trusted) estimate.
void step(FrameResult& result, ZoomedTransform& raw, const cv::Mat& prev, const cv::Mat& curr,
          const MotionMeter& measure, double min_confidence) {
    result.estimate = measure(prev, curr);
    trust_or_hold(result.estimate, min_confidence);
    raw = compose(ZoomedTransform{result.estimate.motion, result.estimate.scale}, raw);
}

}  // namespace

void FrameToFramePath::advance(FrameResult& result, const cv::Mat& prev, const cv::Mat& curr,
                               const MotionMeter& measure) {
    result.analysed = true;
    step(result, raw_, prev, curr, measure, min_confidence_);
}

void ReferencePath::retune(const StabilizerConfig& config) {
    options_ = config.reference;
    min_confidence_ = config.min_confidence;
}

void ReferencePath::restart() {
    raw_ = {};
    have_reference_ = false;
}

void ReferencePath::advance(FrameResult& result, const cv::Mat& prev, const cv::Mat& curr,
                            const MotionMeter& measure) {
    result.analysed = true;
    if (have_reference_) {
        const MotionEstimate to_ref = measure(reference_, curr);
        const cv::Size full = result.size;
        const double reach = options_.max_offset_fraction * std::min(full.width, full.height);
        const bool held =
            to_ref.ok && to_ref.confidence >= std::max(options_.min_confidence, min_confidence_) &&
            std::hypot(to_ref.motion.dx_px, to_ref.motion.dy_px) <= reach &&
            std::fabs(deg_from_rad(to_ref.motion.angle_rad)) <= options_.max_angle_deg;
        if (held) {
            const ZoomedTransform path =
                compose(ZoomedTransform{to_ref.motion, to_ref.scale}, reference_path_);
            result.estimate = to_ref;
            // reported frame to frame
            const ZoomedTransform step = compose(path, inverse(raw_));
            result.estimate.motion = step.rigid;
            result.estimate.scale = step.zoom;
            raw_ = path;
            return;
        }
        result.reanchored = true;
    }
    step(result, raw_, prev, curr, measure, min_confidence_);
}

void ReferencePath::offer_reference(FrameResult& result, const cv::Mat& curr) {
    if (have_reference_ && !result.reanchored) return;
    curr.copyTo(reference_);
    reference_path_ = raw_;
    have_reference_ = true;
    result.reanchored = true;
}

}  // namespace disstab
