// The estimate check of the factory (src/disstab/estimate_check.hpp): the
// frame's border as a second opinion on every measurement (BorderProbe), the
// reported confidence as the estimator's times its temporal consistency
// (MotionTrust), and the correction's gain following that confidence
// (CorrectionEasing). docs/methods.md, "Which motion is the camera's".
#pragma once

#include "disstab/estimate_check.hpp"
#include "trust/border_probe.hpp"
#include "trust/correction_easing.hpp"
#include "trust/motion_trust.hpp"

namespace disstab {

class BorderAndConsistencyCheck final : public EstimateCheck {
public:
    explicit BorderAndConsistencyCheck(const StabilizerConfig& config);

    MotionEstimate check(const cv::Mat& from, const cv::Mat& to, MotionEstimate e, cv::Size full,
                         bool consecutive) override;
    double correction_gain(const MotionEstimate& final_estimate) override;
    void retune(const StabilizerConfig& config) override;
    void restart() override;

private:
    void ask_the_border(const cv::Mat& from, const cv::Mat& to, MotionEstimate& e, cv::Size full,
                        bool consecutive);

    BorderProbeOptions border_options_;
    bool fit_rotation_ = true;
    BorderProbe border_;
    MotionTrust trust_;
    CorrectionEasing easing_;
    double last_step_px_ = 0;  ///< the previous estimate's motion at the corners (analysis px)
};

}  // namespace disstab
