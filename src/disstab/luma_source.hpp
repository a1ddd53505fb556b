// Where the luma is in the frame handed to Stabilizer::push(), and how it
// becomes the 8-bit analysis frame the estimators work on. The frame is a
// view of the caller's buffer (its own stride); nothing is copied before
// the analysis resize, packed formats included.
#pragma once

#include <opencv2/core.hpp>

namespace disstab {

/// How to read luma from the frame passed to Stabilizer::push().
enum class LumaSource {
    Grey,    ///< CV_8UC1: luma plane of a YUV frame, or GRAY8
    RGBA,    ///< CV_8UC4 with R, G, B at bytes 0, 1, 2 (RGBA, RGBx)
    BGRA,    ///< CV_8UC4 with B, G, R at bytes 0, 1, 2 (BGRA, BGRx)
    RGB,     ///< CV_8UC3, R, G, B
    BGR,     ///< CV_8UC3, B, G, R
    YUYV,    ///< CV_8UC2 over packed 4:2:2 with Y at byte 0 (YUY2, YVYU)
    UYVY,    ///< CV_8UC2 over packed 4:2:2 with Y at byte 1 (UYVY)
    Grey10,  ///< CV_16UC1, 10-bit luma in the low bits (I420_10LE, I422_10LE...)
    Grey16,  ///< CV_16UC1, luma in the high bits (P010_10LE, GRAY16_LE)
};

/// The OpenCV type a frame of `source` has.
int luma_source_type(LumaSource source);

/// The 8-bit grey analysis frame of `size` from `frame` (of
/// luma_source_type(source)): area-averaged, then the luma taken (channel,
/// RGB weights, or the top 8 bits). `scratch` is reused between calls.
/// Grey frames give exactly what they gave before the other sources existed.
void luma_to_analysis(const cv::Mat& frame, LumaSource source, cv::Size size, cv::Mat& analysis,
                      cv::Mat& scratch);

}  // namespace disstab
