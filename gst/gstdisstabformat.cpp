/* disstab: digital video stabilization for GStreamer
 *
 * This library is free software; you can redistribute it and/or
 * modify it under the terms of the GNU Lesser General Public
 * License as published by the Free Software Foundation; either
 * version 2.1 of the License, or (at your option) any later version.
 */

/* From a negotiated GstVideoInfo to what the core needs: the planes to warp
 * (size, OpenCV type, subsampling, black) and where the luma is. */

#include "gstdisstabformat.h"

#include <stdexcept>

/* Plane layouts from the format description, so any 8-bit format with up to
 * four bytes per pixel and plane works without a per-format switch. */
static std::vector < GstDisstabPlane > describe_planes (const GstVideoInfo * info)
{
  const GstVideoFormatInfo *finfo = info->finfo;
  const bool rgb = GST_VIDEO_FORMAT_INFO_IS_RGB (finfo);
  const double luma_black =
      info->colorimetry.range == GST_VIDEO_COLOR_RANGE_0_255 ? 0.0 : 16.0;
  std::vector < GstDisstabPlane > planes (GST_VIDEO_INFO_N_PLANES (info));

  if (GST_VIDEO_FORMAT_INFO_DEPTH (finfo, 0) != 8)
    throw std::invalid_argument ("only 8-bit formats are supported");
  for (GstDisstabPlane & p:planes)
    p.format.border = cv::Scalar::all (255);    /* padding bytes such as RGBx's x */

  for (guint c = 0; c < GST_VIDEO_INFO_N_COMPONENTS (info); c++) {
    GstDisstabPlane & p = planes.at (GST_VIDEO_FORMAT_INFO_PLANE (finfo, c));
    const int channels = GST_VIDEO_FORMAT_INFO_PSTRIDE (finfo, c);
    const int offset = GST_VIDEO_FORMAT_INFO_POFFSET (finfo, c);

    if (channels < 1 || channels > 4 || offset >= channels)
      throw std::invalid_argument ("unsupported pixel layout");
    p.cv_type = CV_8UC (channels);
    p.width = GST_VIDEO_INFO_COMP_WIDTH (info, c);
    p.height = GST_VIDEO_INFO_COMP_HEIGHT (info, c);
    p.format.geometry.subsample_x = 1 << GST_VIDEO_FORMAT_INFO_W_SUB (finfo, c);
    p.format.geometry.subsample_y = 1 << GST_VIDEO_FORMAT_INFO_H_SUB (finfo, c);
    if (c == GST_VIDEO_COMP_A)
      p.format.border[offset] = 255.0;
    else if (rgb)
      p.format.border[offset] = 0.0;
    else
      p.format.border[offset] = c == GST_VIDEO_COMP_Y ? luma_black : 128.0;
  }
  return planes;
}

static disstab::LumaSource
luma_source (const GstVideoInfo * info)
{
  const GstVideoFormatInfo *finfo = info->finfo;

  if (!GST_VIDEO_FORMAT_INFO_IS_RGB (finfo))
    return disstab::LumaSource::Grey;   /* YUV or GRAY: plane 0 is luma */
  if (GST_VIDEO_FORMAT_INFO_PSTRIDE (finfo, 0) == 4) {
    if (GST_VIDEO_FORMAT_INFO_POFFSET (finfo, GST_VIDEO_COMP_R) == 0)
      return disstab::LumaSource::RGBA;
    if (GST_VIDEO_FORMAT_INFO_POFFSET (finfo, GST_VIDEO_COMP_B) == 0)
      return disstab::LumaSource::BGRA;
  }
  throw std::invalid_argument ("unsupported RGB layout");
}

GstDisstabFormat
gst_disstab_format_from_info (const GstVideoInfo * info)
{
  GstDisstabFormat format;

  format.planes = describe_planes (info);
  for (const GstDisstabPlane & p:format.planes)
    format.plane_formats.push_back (p.format);
  format.luma = luma_source (info);
  return format;
}

cv::Mat
gst_disstab_plane_view (const GstDisstabFormat & format,
    GstVideoFrame * frame, guint p)
{
  const GstDisstabPlane & l = format.planes.at (p);

  return cv::Mat (l.height, l.width, l.cv_type,
      GST_VIDEO_FRAME_PLANE_DATA (frame, p),
      GST_VIDEO_FRAME_PLANE_STRIDE (frame, p));
}
