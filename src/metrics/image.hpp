// Image-level metrics of disstab-metrics: PSNR and ITF (inter-frame
// transformation fidelity).
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace disstab::metrics {

/// PSNR of identical frames (MSE 0) and the ceiling of every PSNR value.
constexpr double kPsnrCapDb = 100.0;

/// 8-bit single-channel luma of a CV_8UC1, CV_8UC3 (BGR) or CV_8UC4 (BGRA)
/// frame; other depths are scaled from their full range. Shares data with
/// the input for CV_8UC1.
cv::Mat to_grey(const cv::Mat& frame);

/// The centred rectangle keeping `fraction` (0 < fraction <= 1) of the width
/// and of the height.
cv::Rect centre_rect(cv::Size size, double fraction);

/// PSNR in dB of two frames of the same size, on their grey versions over the
/// centre rectangle keeping `centre_fraction` of each dimension:
/// 10 log10(255^2 / MSE), capped at `cap_db` (also the value for MSE = 0).
double psnr_db(const cv::Mat& a, const cv::Mat& b, double centre_fraction = 0.8,
               double cap_db = kPsnrCapDb);

/// ITF: mean PSNR of consecutive frames, (1/(N-1)) sum_k PSNR(I_k, I_{k+1}).
/// Empty for fewer than 2 frames.
std::optional<double> itf_db(const std::vector<cv::Mat>& frames, double centre_fraction = 0.8,
                             double cap_db = kPsnrCapDb);

/// Grey levels at or below this count as black (JPEG/MJPG noise lifts a pure
/// black border to a few levels).
constexpr int kBlackBorderLevel = 16;

/// Share of the frame (0..1) covered by black border: pixels at or below
/// `level` that survive an opening by a 3x3 square (isolated dark texture
/// pixels do not) and are connected to the edge of the frame (a warp border
/// always is; a dark object inside the picture is not).
double black_border_fraction(const cv::Mat& grey, int level = kBlackBorderLevel);

}  // namespace disstab::metrics
