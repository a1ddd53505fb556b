// Test-side helpers for the element tests: build GstBuffers from OpenCV
// images in every format of the element's template, read planes back, and
// describe each format's planes independently of the element's own code.
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace element_test {

constexpr int kFpsN = 30;
constexpr int kFpsD = 1;

/// How each plane of a format is laid out and what black is in it, written
/// out by hand (the element derives this from GstVideoFormatInfo).
struct PlaneSpec {
    int cv_type;
    int subsample;
    cv::Scalar black;
};

inline std::vector<PlaneSpec> plane_specs(GstVideoFormat format) {
    const cv::Scalar rgb_black(0, 0, 0, 255);
    switch (format) {
        case GST_VIDEO_FORMAT_GRAY8:  // full range by default: black is 0
            return {{CV_8UC1, 1, cv::Scalar(0)}};
        case GST_VIDEO_FORMAT_I420:  // limited range by default
            return {{CV_8UC1, 1, cv::Scalar(16)},
                    {CV_8UC1, 2, cv::Scalar(128)},
                    {CV_8UC1, 2, cv::Scalar(128)}};
        case GST_VIDEO_FORMAT_NV12:
            return {{CV_8UC1, 1, cv::Scalar(16)}, {CV_8UC2, 2, cv::Scalar(128, 128)}};
        case GST_VIDEO_FORMAT_RGBA:
        case GST_VIDEO_FORMAT_BGRA:
        case GST_VIDEO_FORMAT_RGBx:
        case GST_VIDEO_FORMAT_BGRx:
            return {{CV_8UC4, 1, rgb_black}};
        default:
            throw std::invalid_argument("no plane spec for this format");
    }
}

inline GstVideoInfo video_info(GstVideoFormat format, int width, int height) {
    GstVideoInfo info;
    gst_video_info_set_format(&info, format, width, height);
    GST_VIDEO_INFO_FPS_N(&info) = kFpsN;
    GST_VIDEO_INFO_FPS_D(&info) = kFpsD;
    return info;
}

/// A cv::Mat over plane p of a mapped frame (visible pixels, frame stride).
inline cv::Mat plane_view(GstVideoFrame* frame, guint p) {
    const std::vector<PlaneSpec> specs = plane_specs(GST_VIDEO_FRAME_FORMAT(frame));
    const PlaneSpec& s = specs.at(p);
    const int w = (GST_VIDEO_FRAME_WIDTH(frame) + s.subsample - 1) / s.subsample;
    const int h = (GST_VIDEO_FRAME_HEIGHT(frame) + s.subsample - 1) / s.subsample;
    return cv::Mat(h, w, s.cv_type, GST_VIDEO_FRAME_PLANE_DATA(frame, p),
                   GST_VIDEO_FRAME_PLANE_STRIDE(frame, p));
}

/// Fill every plane of a buffer of `info` from a CV_8UC1 grey or CV_8UC3
/// BGR image of the frame size.
inline GstBuffer* make_frame(const GstVideoInfo& info, const cv::Mat& image) {
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
    gst_buffer_memset(buf, 0, 0x5a, GST_VIDEO_INFO_SIZE(&info));  // deterministic padding
    GstVideoFrame frame;
    if (!gst_video_frame_map(&frame, &info, buf, GST_MAP_WRITE))
        throw std::runtime_error("cannot map a new buffer");

    cv::Mat bgr, grey;
    if (image.channels() == 1) {
        grey = image;
        cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    } else {
        bgr = image;
        cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    }

    const GstVideoFormat format = GST_VIDEO_INFO_FORMAT(&info);
    switch (format) {
        case GST_VIDEO_FORMAT_GRAY8: {
            cv::Mat y = plane_view(&frame, 0);
            grey.copyTo(y);
            break;
        }
        case GST_VIDEO_FORMAT_I420:
        case GST_VIDEO_FORMAT_NV12: {
            cv::Mat ycrcb, chroma;
            cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
            std::vector<cv::Mat> c;
            cv::split(ycrcb, c);
            cv::Mat y = plane_view(&frame, 0);
            c[0].copyTo(y);
            cv::Mat u = plane_view(&frame, 1);
            cv::Mat cb, cr;
            cv::resize(c[2], cb, u.size(), 0, 0, cv::INTER_AREA);
            cv::resize(c[1], cr, u.size(), 0, 0, cv::INTER_AREA);
            if (format == GST_VIDEO_FORMAT_I420) {
                cb.copyTo(u);
                cv::Mat v = plane_view(&frame, 2);
                cr.copyTo(v);
            } else {
                cv::merge(std::vector<cv::Mat>{cb, cr}, chroma);
                chroma.copyTo(u);
            }
            break;
        }
        case GST_VIDEO_FORMAT_RGBA:
        case GST_VIDEO_FORMAT_RGBx: {
            cv::Mat out = plane_view(&frame, 0);
            cv::cvtColor(bgr, out, cv::COLOR_BGR2RGBA);
            break;
        }
        case GST_VIDEO_FORMAT_BGRA:
        case GST_VIDEO_FORMAT_BGRx: {
            cv::Mat out = plane_view(&frame, 0);
            cv::cvtColor(bgr, out, cv::COLOR_BGR2BGRA);
            break;
        }
        default:
            gst_video_frame_unmap(&frame);
            gst_buffer_unref(buf);
            throw std::invalid_argument("make_frame: unsupported format");
    }
    gst_video_frame_unmap(&frame);
    return buf;
}

/// Timestamps of frame `index` at kFpsN/kFpsD.
inline void stamp(GstBuffer* buf, guint64 index) {
    GST_BUFFER_PTS(buf) = gst_util_uint64_scale(index, GST_SECOND * kFpsD, kFpsN);
    GST_BUFFER_DTS(buf) = GST_BUFFER_PTS(buf);
    GST_BUFFER_DURATION(buf) = gst_util_uint64_scale(1, GST_SECOND * kFpsD, kFpsN);
    GST_BUFFER_OFFSET(buf) = index;
    GST_BUFFER_OFFSET_END(buf) = index + 1;
}

/// Deep copies of every plane (visible pixels only).
inline std::vector<cv::Mat> planes_of(GstBuffer* buf, const GstVideoInfo& info) {
    GstVideoFrame frame;
    if (!gst_video_frame_map(&frame, &info, buf, GST_MAP_READ))
        throw std::runtime_error("cannot map a buffer for reading");
    std::vector<cv::Mat> planes;
    for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(&frame); ++p)
        planes.push_back(plane_view(&frame, p).clone());
    gst_video_frame_unmap(&frame);
    return planes;
}

/// The luma of a frame as a CV_8UC1 image (plane 0, or grey from RGB).
inline cv::Mat luma_of(GstBuffer* buf, const GstVideoInfo& info) {
    const cv::Mat p0 = planes_of(buf, info).at(0);
    if (p0.channels() == 1) return p0;
    cv::Mat grey;
    const GstVideoFormat f = GST_VIDEO_INFO_FORMAT(&info);
    const bool rgb_first = f == GST_VIDEO_FORMAT_RGBA || f == GST_VIDEO_FORMAT_RGBx;
    cv::cvtColor(p0, grey, rgb_first ? cv::COLOR_RGBA2GRAY : cv::COLOR_BGRA2GRAY);
    return grey;
}

/// Number of bytes that differ between two images of the same size/type.
inline int count_different(const cv::Mat& a, const cv::Mat& b) {
    if (a.size() != b.size() || a.type() != b.type()) return -1;
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    return cv::countNonZero(diff.reshape(1));
}

inline double max_difference(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    double mx = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &mx);
    return mx;
}

/// True when every visible pixel of every plane is the same.
inline bool frames_identical(GstBuffer* a, GstBuffer* b, const GstVideoInfo& info) {
    const auto pa = planes_of(a, info), pb = planes_of(b, info);
    if (pa.size() != pb.size()) return false;
    for (size_t i = 0; i < pa.size(); ++i)
        if (count_different(pa[i], pb[i]) != 0) return false;
    return true;
}

}  // namespace element_test
