/* disstab: digital video stabilization for GStreamer
 *
 * This library is free software; you can redistribute it and/or
 * modify it under the terms of the GNU Lesser General Public
 * License as published by the Free Software Foundation; either
 * version 2.1 of the License, or (at your option) any later version.
 */

/* From a negotiated GstVideoInfo to what the core needs: the planes to warp
 * (size, OpenCV type, subsampling, black) and where the luma is. Everything
 * is derived from the format description (pixel strides, offsets, depth,
 * shift), so a format needs no case of its own, except packed 4:2:2, whose
 * chroma samples sit between the luma bytes and must not be interpolated
 * with them. */

#include "gstdisstabformat.h"

#include <stdexcept>

#include <opencv2/imgproc.hpp>

/* Packed 4:2:2 (YUY2, YVYU, UYVY): one plane of 4-byte macropixels with two
 * Y and one U and V sample. */
static bool
is_packed_422 (const GstVideoFormatInfo *finfo)
{
  return !GST_VIDEO_FORMAT_INFO_IS_RGB (finfo) &&
         GST_VIDEO_FORMAT_INFO_N_PLANES (finfo) == 1 &&
         GST_VIDEO_FORMAT_INFO_N_COMPONENTS (finfo) == 3 &&
         GST_VIDEO_FORMAT_INFO_DEPTH (finfo, 0) == 8 &&
         GST_VIDEO_FORMAT_INFO_PSTRIDE (finfo, GST_VIDEO_COMP_Y) == 2 &&
         GST_VIDEO_FORMAT_INFO_PSTRIDE (finfo, GST_VIDEO_COMP_U) == 4 &&
         GST_VIDEO_FORMAT_INFO_W_SUB (finfo, GST_VIDEO_COMP_U) == 1;
}

/* Warped as a Y plane and a 2-channel UV plane (NV16's layout). */
static void
describe_packed_422 (const GstVideoInfo *info, GstDisstabFormat &format)
{
  const GstVideoFormatInfo *finfo = info->finfo;
  const double luma_black =
      info->colorimetry.range == GST_VIDEO_COLOR_RANGE_0_255 ? 0.0 : 16.0;

  format.planes.resize (2);
  format.planes[0].width = GST_VIDEO_INFO_WIDTH (info);
  format.planes[0].height = GST_VIDEO_INFO_HEIGHT (info);
  format.planes[0].cv_type = CV_8UC1;
  format.planes[0].format.border = cv::Scalar::all (luma_black);
  format.planes[1].width = GST_VIDEO_INFO_COMP_WIDTH (info, GST_VIDEO_COMP_U);
  format.planes[1].height = GST_VIDEO_INFO_HEIGHT (info);
  format.planes[1].cv_type = CV_8UC2;
  format.planes[1].format.geometry.subsample_x = 2;
  format.planes[1].format.border = cv::Scalar::all (128.0);
  format.packed_y = GST_VIDEO_FORMAT_INFO_POFFSET (finfo, GST_VIDEO_COMP_Y);
  format.packed_u = GST_VIDEO_FORMAT_INFO_POFFSET (finfo, GST_VIDEO_COMP_U);
  format.packed_v = GST_VIDEO_FORMAT_INFO_POFFSET (finfo, GST_VIDEO_COMP_V);
  format.luma = format.packed_y == 0 ? disstab::LumaSource::YUYV
                                     : disstab::LumaSource::UYVY;
  format.luma_type = CV_8UC2;
}

/* The byte offset of component @c in its pixel. GStreamer 1.22 gives
 * P010_10LE's V the offset 1, in samples where every other format counts
 * bytes (GST_VIDEO_FORMAT_INFO_POFFSET); a 16-bit sample starts at an even
 * byte. */
static int
sample_offset (const GstVideoFormatInfo *finfo, guint c)
{
  const int offset = GST_VIDEO_FORMAT_INFO_POFFSET (finfo, c);

  return GST_VIDEO_FORMAT_INFO_DEPTH (finfo, c) > 8 && offset % 2 != 0
             ? 2 * offset
             : offset;
}

/* Plane layouts from the format description: 8-bit samples, or 16-bit
 * words (10-bit in the low bits, or MSB-aligned), up to four a pixel. */
static void
describe_planes (const GstVideoInfo *info, GstDisstabFormat &format)
{
  const GstVideoFormatInfo *finfo = info->finfo;
  const bool rgb = GST_VIDEO_FORMAT_INFO_IS_RGB (finfo);
  const guint depth = GST_VIDEO_FORMAT_INFO_DEPTH (finfo, 0);
  const guint shift = GST_VIDEO_FORMAT_INFO_SHIFT (finfo, 0);
  const int bytes = depth > 8 ? 2 : 1;
  /* an 8-bit level at this depth and alignment */
  const double level = double ((1 << (depth - 8)) << shift);
  const double luma_black =
      info->colorimetry.range == GST_VIDEO_COLOR_RANGE_0_255 ? 0.0 : 16.0;

  if (depth != 8 && depth != 10 && depth != 16)
    throw std::invalid_argument ("unsupported sample depth");
  if (bytes == 2 &&
      GST_VIDEO_FORMAT_INFO_IS_LE (finfo) != (G_BYTE_ORDER == G_LITTLE_ENDIAN))
    throw std::invalid_argument ("16-bit samples not in host byte order");
  format.planes.resize (GST_VIDEO_INFO_N_PLANES (info));
  for (GstDisstabPlane &p : format.planes)
    p.format.border =
        cv::Scalar::all (255); /* padding bytes such as RGBx's x */

  for (guint c = 0; c < GST_VIDEO_INFO_N_COMPONENTS (info); c++) {
    GstDisstabPlane &p =
        format.planes.at (GST_VIDEO_FORMAT_INFO_PLANE (finfo, c));
    const int pstride = GST_VIDEO_FORMAT_INFO_PSTRIDE (finfo, c);
    const int channels = pstride / bytes;
    const int channel = sample_offset (finfo, c) / bytes;

    if (pstride % bytes != 0 || channels < 1 || channels > 4 ||
        channel >= channels ||
        GST_VIDEO_FORMAT_INFO_DEPTH (finfo, c) != depth ||
        GST_VIDEO_FORMAT_INFO_SHIFT (finfo, c) != shift)
      throw std::invalid_argument ("unsupported pixel layout");
    p.cv_type = CV_MAKETYPE (bytes == 1 ? CV_8U : CV_16U, channels);
    p.width = GST_VIDEO_INFO_COMP_WIDTH (info, c);
    p.height = GST_VIDEO_INFO_COMP_HEIGHT (info, c);
    p.format.geometry.subsample_x = 1 << GST_VIDEO_FORMAT_INFO_W_SUB (finfo, c);
    p.format.geometry.subsample_y = 1 << GST_VIDEO_FORMAT_INFO_H_SUB (finfo, c);
    if (c == GST_VIDEO_COMP_A)
      p.format.border[channel] = double (((1 << depth) - 1) << shift);
    else if (rgb)
      p.format.border[channel] = 0.0;
    else
      p.format.border[channel] =
          (c == GST_VIDEO_COMP_Y ? luma_black : 128.0) * level;
  }
  format.luma_type = format.planes.at (0).cv_type;
  format.low_bits = (int)shift;
}

static disstab::LumaSource
luma_source (const GstVideoInfo *info)
{
  const GstVideoFormatInfo *finfo = info->finfo;
  const int pstride = GST_VIDEO_FORMAT_INFO_PSTRIDE (finfo, 0);
  const guint depth = GST_VIDEO_FORMAT_INFO_DEPTH (finfo, 0);

  if (!GST_VIDEO_FORMAT_INFO_IS_RGB (finfo)) {
    /* YUV or GRAY: plane 0 is luma */
    if (pstride == 1)
      return disstab::LumaSource::Grey;
    if (pstride == 2 && depth + GST_VIDEO_FORMAT_INFO_SHIFT (finfo, 0) == 16)
      return disstab::LumaSource::Grey16;
    if (pstride == 2 && depth == 10)
      return disstab::LumaSource::Grey10;
    throw std::invalid_argument ("unsupported luma layout");
  }
  const bool r_first =
      GST_VIDEO_FORMAT_INFO_POFFSET (finfo, GST_VIDEO_COMP_R) == 0;
  const bool b_first =
      GST_VIDEO_FORMAT_INFO_POFFSET (finfo, GST_VIDEO_COMP_B) == 0;
  if (depth == 8 && pstride == 4 && (r_first || b_first))
    return r_first ? disstab::LumaSource::RGBA : disstab::LumaSource::BGRA;
  if (depth == 8 && pstride == 3 && (r_first || b_first))
    return r_first ? disstab::LumaSource::RGB : disstab::LumaSource::BGR;
  throw std::invalid_argument ("unsupported RGB layout");
}

GstDisstabFormat
gst_disstab_format_from_info (const GstVideoInfo *info)
{
  GstDisstabFormat format;

  if (is_packed_422 (info->finfo)) {
    describe_packed_422 (info, format);
  } else {
    describe_planes (info, format);
    format.luma = luma_source (info);
  }
  for (const GstDisstabPlane &p : format.planes)
    format.plane_formats.push_back (p.format);
  return format;
}

static cv::Mat
frame_plane (GstVideoFrame *frame, guint p, int width, int height, int type)
{
  return cv::Mat (height, width, type, GST_VIDEO_FRAME_PLANE_DATA (frame, p),
      GST_VIDEO_FRAME_PLANE_STRIDE (frame, p));
}

cv::Mat
gst_disstab_luma_view (const GstDisstabFormat &format, GstVideoFrame *frame)
{
  return frame_plane (frame, 0, GST_VIDEO_FRAME_WIDTH (frame),
      GST_VIDEO_FRAME_HEIGHT (frame), format.luma_type);
}

/* The macropixels of a packed 4:2:2 frame, one CV_8UC4 pixel each. */
static cv::Mat
macropixels (const GstDisstabFormat &format, GstVideoFrame *frame)
{
  return frame_plane (frame, 0, format.planes[1].width, format.planes[1].height,
      CV_8UC4);
}

void
gst_disstab_format_load (const GstDisstabFormat &format, GstVideoFrame *frame,
    std::vector<cv::Mat> &planes, bool output)
{
  planes.resize (format.planes.size ());
  if (format.packed_y < 0) {
    for (guint p = 0; p < format.planes.size (); p++) {
      const GstDisstabPlane &l = format.planes[p];
      planes[p] = frame_plane (frame, p, l.width, l.height, l.cv_type);
    }
    return;
  }
  for (guint p = 0; p < format.planes.size (); p++) {
    const GstDisstabPlane &l = format.planes[p];
    if (planes[p].u == NULL) /* a view of an earlier frame: not ours */
      planes[p].release ();
    planes[p].create (l.height, l.width, l.cv_type); /* reused */
  }
  if (output)
    return;
  const cv::Mat luma = gst_disstab_luma_view (format, frame);
  const cv::Mat pixels = macropixels (format, frame);
  const int uv_from_to[] = { format.packed_u, 0, format.packed_v, 1 };
  cv::extractChannel (luma, planes[0], format.packed_y);
  cv::mixChannels (&pixels, 1, &planes[1], 1, uv_from_to, 2);
}

void
gst_disstab_format_store (const GstDisstabFormat &format,
    std::vector<cv::Mat> &planes, GstVideoFrame *frame)
{
  if (format.low_bits > 0) {
    /* round to the format's precision */
    const double half = double (1 << (format.low_bits - 1));
    const cv::Scalar mask =
        cv::Scalar::all (double (0xffff & ~((1 << format.low_bits) - 1)));
    for (cv::Mat &plane : planes) {
      cv::add (plane, cv::Scalar::all (half), plane);
      cv::bitwise_and (plane, mask, plane);
    }
  }
  if (format.packed_y < 0)
    return;
  cv::Mat luma = gst_disstab_luma_view (format, frame);
  cv::Mat pixels = macropixels (format, frame);
  const int uv_from_to[] = { 0, format.packed_u, 1, format.packed_v };
  cv::insertChannel (planes[0], luma, format.packed_y);
  cv::mixChannels (&planes[1], 1, &pixels, 1, uv_from_to, 2);
}
