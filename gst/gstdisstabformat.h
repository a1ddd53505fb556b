/* disstab: digital video stabilization for GStreamer
 *
 * This library is free software; you can redistribute it and/or
 * modify it under the terms of the GNU Lesser General Public
 * License as published by the Free Software Foundation; either
 * version 2.1 of the License, or (at your option) any later version.
 */
#ifndef __GST_DISSTAB_FORMAT_H__
#define __GST_DISSTAB_FORMAT_H__

#include <vector>

#include <gst/video/video.h>
#include <opencv2/core.hpp>

#include "disstab/stabilizer.hpp"

/* The raw video formats the element accepts, for its pad templates
 * (docs/element.md, Caps). */
#define GST_DISSTAB_VIDEO_FORMATS                                              \
  "{ I420, YV12, NV12, NV21, NV16, NV61, "                                     \
  "NV24, Y41B, Y42B, Y444, YUY2, YVYU, UYVY, GRAY8, RGB, BGR, RGBA, "          \
  "BGRA, RGBx, BGRx, I420_10LE, I422_10LE, Y444_10LE, P010_10LE, "             \
  "GRAY16_LE }"

/* One plane the core warps: a plane of the frame, or for packed 4:2:2 one
 * unpacked from it. */
struct GstDisstabPlane
{
  int width = 0, height = 0, cv_type = CV_8UC1;
  disstab::PlaneFormat format; /* subsampling and black */
};

/* How the core sees frames of one negotiated format: the planes it warps,
 * where the luma it analyses is, and what the element converts. */
struct GstDisstabFormat
{
  std::vector<GstDisstabPlane> planes;
  /* the planes' formats, as Stabilizer::render takes them */
  std::vector<disstab::PlaneFormat> plane_formats;
  disstab::LumaSource luma = disstab::LumaSource::Grey;
  int luma_type = CV_8UC1; /* the luma view of plane 0 */
  /* packed 4:2:2 (YUY2, YVYU, UYVY): byte offsets of Y, U and V in a
   * 4-byte macropixel; warped as a Y and a UV plane, unpacked and packed
   * again around the warp. -1: not packed. */
  int packed_y = -1, packed_u = -1, packed_v = -1;
  /* MSB-aligned samples (P010_10LE: 6): low bits kept zero after the warp */
  int low_bits = 0;
};

/* Throws std::invalid_argument for a format the core cannot take. */
GstDisstabFormat gst_disstab_format_from_info (const GstVideoInfo *info);

/* The luma the core analyses, a view of the frame's plane 0 (packed
 * formats too: the core reads their Y bytes in place). */
cv::Mat gst_disstab_luma_view (const GstDisstabFormat &format,
    GstVideoFrame *frame);

/* The planes of @frame as the core warps them: views, or for packed 4:2:2
 * the unpacked planes (in @planes' own buffers, reused). Output planes are
 * written back with gst_disstab_format_store after the warp. */
void gst_disstab_format_load (const GstDisstabFormat &format,
    GstVideoFrame *frame, std::vector<cv::Mat> &planes, bool output);
void gst_disstab_format_store (const GstDisstabFormat &format,
    std::vector<cv::Mat> &planes, GstVideoFrame *frame);

#endif /* __GST_DISSTAB_FORMAT_H__ */
