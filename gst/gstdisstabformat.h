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

/* The raw video formats the element accepts, for its pad templates. */
#define GST_DISSTAB_VIDEO_FORMATS "{ I420, NV12, GRAY8, RGBA, BGRA, RGBx, BGRx }"

/* How to wrap and warp one plane of the negotiated format. */
struct GstDisstabPlane
{
  int width = 0, height = 0, cv_type = CV_8UC1;
  disstab::PlaneFormat format;  /* subsampling and black */
};

/* How the core sees frames of one negotiated format: the planes it warps
 * and how it reads the luma. */
struct GstDisstabFormat
{
  std::vector < GstDisstabPlane > planes;
  /* the planes' formats, as Stabilizer::render takes them */
  std::vector < disstab::PlaneFormat > plane_formats;
  disstab::LumaSource luma = disstab::LumaSource::Grey;
};

/* Throws std::invalid_argument for a format the core cannot take. */
GstDisstabFormat gst_disstab_format_from_info (const GstVideoInfo * info);

/* A cv::Mat over plane @p of a mapped frame, with the frame's own stride. */
cv::Mat gst_disstab_plane_view (const GstDisstabFormat & format,
    GstVideoFrame * frame, guint p);

#endif /* __GST_DISSTAB_FORMAT_H__ */
