#include "disstab/luma_source.hpp"

#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "warp/affine_compensator.hpp"

namespace disstab {

int luma_source_type(LumaSource source) {
    switch (source) {
        case LumaSource::Grey:
            return CV_8UC1;
        case LumaSource::RGBA:
        case LumaSource::BGRA:
            return CV_8UC4;
        case LumaSource::RGB:
        case LumaSource::BGR:
            return CV_8UC3;
        case LumaSource::YUYV:
        case LumaSource::UYVY:
            return CV_8UC2;
        case LumaSource::Grey10:
        case LumaSource::Grey16:
            return CV_16UC1;
    }
    throw std::invalid_argument("luma_source_type: unknown luma source");
}

void luma_to_analysis(const cv::Mat& frame, LumaSource source, cv::Size size, cv::Mat& analysis,
                      cv::Mat& scratch) {
    if (source == LumaSource::Grey) {
        if (size == frame.size())
            frame.copyTo(analysis);
        else if (!area_downscale(frame, analysis, size))  // the same pixels, faster (x3, x4...)
            cv::resize(frame, analysis, size, 0, 0, cv::INTER_AREA);
        return;
    }
    // Averaging first and taking the luma after touches the fewest bytes;
    // both are linear per channel, so the order changes no more than rounding.
    const cv::Mat* small = &frame;
    if (size != frame.size()) {
        cv::resize(frame, scratch, size, 0, 0, cv::INTER_AREA);
        small = &scratch;
    }
    switch (source) {
        case LumaSource::RGBA:
            cv::cvtColor(*small, analysis, cv::COLOR_RGBA2GRAY);
            break;
        case LumaSource::BGRA:
            cv::cvtColor(*small, analysis, cv::COLOR_BGRA2GRAY);
            break;
        case LumaSource::RGB:
            cv::cvtColor(*small, analysis, cv::COLOR_RGB2GRAY);
            break;
        case LumaSource::BGR:
            cv::cvtColor(*small, analysis, cv::COLOR_BGR2GRAY);
            break;
        case LumaSource::YUYV:
        case LumaSource::UYVY:
            // the averaged chroma channel mixes U and V: dropped
            cv::extractChannel(*small, analysis, source == LumaSource::YUYV ? 0 : 1);
            break;
        case LumaSource::Grey10:
            small->convertTo(analysis, CV_8U, 1.0 / 4.0);
            break;
        case LumaSource::Grey16:
            small->convertTo(analysis, CV_8U, 1.0 / 256.0);
            break;
        case LumaSource::Grey:
            break;
    }
}

}  // namespace disstab
