/* disstab: digital video stabilization for GStreamer
 *
 * This library is free software; you can redistribute it and/or
 * modify it under the terms of the GNU Library General Public
 * License as published by the Free Software Foundation; either
 * version 2.1 of the License, or (at your option) any later version.
 */

/**
 * SECTION:element-disstab
 * @title: disstab
 *
 * Removes camera shake. For every frame disstab estimates the rigid camera
 * motion from the previous frame (#GstDisstab:method), accumulates it into
 * the camera path, smooths that path (#GstDisstab:smoother) and warps the
 * frame (every plane, in its native format) so that the output follows the
 * smoothed path. Areas uncovered by the warp are black by default;
 * #GstDisstab:border replicates or mirrors the edge, zooms them out of
 * sight (fixed or adaptive zoom) or fills them from the previous output.
 *
 * #GstDisstab:motion-model (and its alias #GstDisstab:rotation) chooses
 * translation-only, rigid or similarity (zoom) motion; #GstDisstab:tripod
 * locks the view to a reference frame. #GstDisstab:transform-file writes
 * every frame's motion, paths and correction to a CSV file
 * (docs/transform-format.md), and #GstDisstab:transform-input applies such
 * a file instead of estimating, at any resolution. Every output buffer
 * carries a #GstVideoAffineTransformationMeta with the applied correction.
 *
 * A smoother that looks ahead (#GstDisstab:lookahead; moving-average holds
 * at least one frame) delays the output by that many frames. The delay is
 * added to the LATENCY query, and a latency message is posted when it
 * changes. Only a flush drops held frames: they are pushed out at EOS and
 * before new caps, finished with the path they had at a DISCONT, and
 * finished before a change of #GstDisstab:method, #GstDisstab:smoother,
 * #GstDisstab:lookahead or #GstDisstab:analysis-scale rebuilds the core. A
 * DISCONT buffer, new caps, a flush or such a change restarts the camera
 * path.
 *
 * With #GstDisstab:post-messages, an element message named `disstab` is
 * posted for every output frame, with the fields `timestamp`, `stream-time`,
 * `running-time` (guint64); `dx`, `dy` (pixels) and `dtheta` (degrees): the
 * motion from the previous frame; `confidence` (0..1); `correction-x`,
 * `correction-y`, `correction-theta`: the transform applied to the frame;
 * `path-x`, `path-y`, `path-theta`: the measured camera path;
 * `smoothed-x`, `smoothed-y`, `smoothed-theta`: the path the output follows
 * (all gdouble, angles in degrees); `zoom`: the zoom applied about the
 * centre after the correction, and `dzoom`: the estimated zoom from the
 * previous frame (gdouble, 1 unless a zoom is involved); and `analysed`
 * (gboolean, FALSE on the first frame after a restart and for frames too
 * small to analyse).
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 filesrc location=shaky.mp4 ! decodebin ! videoconvert ! \
 *     disstab post-messages=true ! videoconvert ! autovideosink
 * ]|
 */

#include "gstdisstab.h"

#include <deque>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/stabilizer.hpp"
#include "io/transform_log.hpp"
#include "warp/normalised_matrix.hpp"
#include "gstdisstabenums.h"

GST_DEBUG_CATEGORY_STATIC (gst_disstab_debug);
#define GST_CAT_DEFAULT gst_disstab_debug

enum
{
  PROP_0,
  PROP_METHOD,
  PROP_SMOOTHER,
  PROP_LOOKAHEAD,
  PROP_ANALYSIS_SCALE,
  PROP_KALMAN_PROCESS_NOISE,
  PROP_KALMAN_MEASUREMENT_NOISE,
  PROP_POST_MESSAGES,
  PROP_COMPENSATION,
  PROP_MAX_SHIFT_X,
  PROP_MAX_SHIFT_Y,
  PROP_MAX_ANGLE,
  PROP_KMEANS_FLOW,
  PROP_BORDER,
  PROP_ZOOM_PERCENT,
  PROP_ZOOM_SPEED,
  PROP_MOTION_MODEL,
  PROP_ROTATION,
  PROP_TRIPOD,
  PROP_TRANSFORM_FILE,
  PROP_TRANSFORM_INPUT,
  PROP_TRANSFORM_INPUT_MODE,
  PROP_THREADS,
};

#define VIDEO_FORMATS "{ I420, NV12, GRAY8, RGBA, BGRA, RGBx, BGRx }"

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink",
    GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (VIDEO_FORMATS)));

static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src",
    GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (VIDEO_FORMATS)));

/* Property values, written by the application, read by the streaming
 * thread at frame boundaries. GST_OBJECT_LOCK. */
struct GstDisstabSettings
{
  GstDisstabMethod method;
  GstDisstabSmoother smoother;
  guint lookahead;
  gdouble analysis_scale;
  gdouble kalman_process_noise;
  gdouble kalman_measurement_noise;
  gboolean post_messages;
  GstDisstabCompensation compensation;
  gdouble max_shift_x;
  gdouble max_shift_y;
  gdouble max_angle;
  GstDisstabFlow kmeans_flow;
  GstDisstabBorder border;
  gdouble zoom_percent;
  gdouble zoom_speed;
  GstDisstabMotionModel motion_model;
  gboolean tripod;
  gchar *transform_file;        /* NULL/READY only */
  gchar *transform_input;       /* NULL/READY only */
  GstDisstabTransformInputMode transform_input_mode;
  guint threads;                /* 0: all cores */
  gboolean dirty;
};

/* How to wrap and warp one plane of the negotiated format. */
struct PlaneLayout
{
  int width = 0, height = 0, cv_type = CV_8UC1;
  disstab::PlaneFormat format;  /* subsampling and black */
};

/* *INDENT-OFF* */
/* C++ state, touched by the streaming thread only. */
struct GstDisstabState
{
  std::unique_ptr<disstab::Stabilizer> stabilizer;
  std::deque<GstBuffer *> held;             /* frames awaiting a result, oldest first */
  std::deque<disstab::FrameResult> ready;   /* results taken before a rebuild */
  disstab::FrameResult current;             /* the frame in transform_frame */
  std::vector<PlaneLayout> planes;
  /* gst_disstab_warp's arguments, kept so that a frame allocates nothing:
   * the plane formats (set with planes) and the plane views (per frame) */
  std::vector<disstab::PlaneFormat> plane_formats;
  std::vector<cv::Mat> src_planes, dst_planes;
  disstab::LumaSource luma = disstab::LumaSource::Grey;
  GstVideoInfo info;
  bool have_info = false;
  bool post_messages = false;
  bool warning_posted = false;
  /* gap detection (gst_disstab_detect_gap): the PTS of the last frame
   * analysed, and frames lost since (QoS drop, GAP event) */
  GstClockTime last_pts = GST_CLOCK_TIME_NONE;
  bool frames_lost = false;
  bool invalid_buffer_posted = false;   /* the warning, once per caps */

  GstDisstabState () { gst_video_info_init (&info); }
  ~GstDisstabState () { drop_held (); }

  void drop_held () {
    for (GstBuffer *buf : held)
      gst_buffer_unref (buf);
    held.clear ();
    ready.clear ();
  }
};
/* *INDENT-ON* */

struct _GstDisstab
{
  GstVideoFilter parent;

  GstDisstabSettings settings;  /* GST_OBJECT_LOCK */
  gint latency_frames;          /* GST_OBJECT_LOCK, for the LATENCY query */
  gint fps_n, fps_d;            /* GST_OBJECT_LOCK; fps_n 0: unknown */

  GstDisstabState *state;
};

#define gst_disstab_parent_class parent_class
G_DEFINE_TYPE_WITH_CODE (GstDisstab, gst_disstab, GST_TYPE_VIDEO_FILTER,
    GST_DEBUG_CATEGORY_INIT (gst_disstab_debug, "disstab", 0,
        "video stabilizer"));
GST_ELEMENT_REGISTER_DEFINE (disstab, "disstab", GST_RANK_NONE,
    GST_TYPE_DISSTAB);

/* Runs @f, turning any exception into an element error: nothing thrown by
 * the core may unwind through GStreamer's C frames. */
template < typename F > static bool
guarded (GstDisstab * self, F && f)
{
  try {
    f ();
    return true;
  } catch (const std::invalid_argument & e) {
    GST_ELEMENT_ERROR (self, LIBRARY, SETTINGS,
        ("Invalid video stabilizer configuration"), ("%s", e.what ()));
  } catch (const disstab::TransformFileError & e) {
    if (e.writing ())
      GST_ELEMENT_ERROR (self, RESOURCE, OPEN_WRITE,
          ("Could not write the transform file"), ("%s", e.what ()));
    else
      GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
          ("Could not read the transform file"), ("%s", e.what ()));
  } catch (const cv::Exception & e) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Video stabilization failed"),
        ("OpenCV: %s", e.what ()));
  } catch (const std::exception & e) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Video stabilization failed"),
        ("%s", e.what ()));
  } catch (...) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Video stabilization failed"),
        ("unknown exception"));
  }
  return false;
}

/* The one mapping from properties to the core configuration; everything the
 * element does not expose keeps the core's default. */
static disstab::StabilizerConfig
settings_to_config (const GstDisstabSettings * s)
{
  disstab::StabilizerConfig config;

  config.method = static_cast < disstab::MethodKind > (s->method);
  config.smoother = static_cast < disstab::SmootherKind > (s->smoother);
  config.lookahead_frames = static_cast < int >(s->lookahead);
  config.analysis_scale = s->analysis_scale;
  config.kalman.process_noise = s->kalman_process_noise;
  config.kalman.measurement_noise = s->kalman_measurement_noise;
  config.compensation = static_cast < disstab::CompensationKind > (s->compensation);
  config.limits.max_shift_x_px = s->max_shift_x;
  config.limits.max_shift_y_px = s->max_shift_y;
  config.limits.max_angle_deg = s->max_angle;
  config.kmeans.flow = static_cast < disstab::DenseFlowKind > (s->kmeans_flow);
  config.border.kind = static_cast < disstab::BorderKind > (s->border);
  config.border.zoom_percent = s->zoom_percent;
  config.border.zoom_speed_percent = s->zoom_speed;
  config.motion_model = static_cast < disstab::MotionModel > (s->motion_model);
  config.tripod = s->tripod;
  config.transform_output = s->transform_file ? s->transform_file : "";
  config.transform_input = s->transform_input ? s->transform_input : "";
  config.transform_input_mode =
      static_cast < disstab::TransformInputMode > (s->transform_input_mode);
  config.threads = static_cast < int >(s->threads);
  return config;
}

static disstab::Logger
make_logger (GstDisstab * self)
{
  return [self] (disstab::LogLevel level, const std::string & text) {
    switch (level) {
      case disstab::LogLevel::Debug:
        GST_DEBUG_OBJECT (self, "%s", text.c_str ());
        break;
      case disstab::LogLevel::Info:
        GST_INFO_OBJECT (self, "%s", text.c_str ());
        break;
      case disstab::LogLevel::Warning:
        GST_WARNING_OBJECT (self, "%s", text.c_str ());
        /* the application hears about a degraded stream once, not per frame */
        if (!self->state->warning_posted) {
          self->state->warning_posted = true;
          GST_ELEMENT_WARNING (self, STREAM, FAILED, ("%s", text.c_str ()),
              (NULL));
        }
        break;
    }
  };
}

/* Plane layouts from the format description, so any 8-bit format with up to
 * four bytes per pixel and plane works without a per-format switch. */
static std::vector < PlaneLayout > describe_planes (const GstVideoInfo * info)
{
  const GstVideoFormatInfo *finfo = info->finfo;
  const bool rgb = GST_VIDEO_FORMAT_INFO_IS_RGB (finfo);
  const double luma_black =
      info->colorimetry.range == GST_VIDEO_COLOR_RANGE_0_255 ? 0.0 : 16.0;
  std::vector < PlaneLayout > planes (GST_VIDEO_INFO_N_PLANES (info));

  if (GST_VIDEO_FORMAT_INFO_DEPTH (finfo, 0) != 8)
    throw std::invalid_argument ("only 8-bit formats are supported");
  for (PlaneLayout & p:planes)
    p.format.border = cv::Scalar::all (255);    /* padding bytes such as RGBx's x */

  for (guint c = 0; c < GST_VIDEO_INFO_N_COMPONENTS (info); c++) {
    PlaneLayout & p = planes.at (GST_VIDEO_FORMAT_INFO_PLANE (finfo, c));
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

/* A cv::Mat over plane @p of a mapped frame, with the frame's own stride. */
static cv::Mat
plane_view (const GstDisstabState * state, GstVideoFrame * frame, guint p)
{
  const PlaneLayout & l = state->planes.at (p);

  return cv::Mat (l.height, l.width, l.cv_type,
      GST_VIDEO_FRAME_PLANE_DATA (frame, p),
      GST_VIDEO_FRAME_PLANE_STRIDE (frame, p));
}

static void
gst_disstab_update_latency (GstDisstab * self)
{
  const gint frames = self->state->stabilizer->latency_frames ();
  gint previous;

  GST_OBJECT_LOCK (self);
  previous = self->latency_frames;
  self->latency_frames = frames;
  GST_OBJECT_UNLOCK (self);

  if (frames == previous)
    return;
  GST_INFO_OBJECT (self, "latency is now %d frames", frames);
  gst_element_post_message (GST_ELEMENT (self),
      gst_message_new_latency (GST_OBJECT (self)));
  /* holding more frames keeps more upstream buffers than the allocation
   * proposed: have upstream ask again (propose_allocation adds them) */
  if (frames > previous && self->state->have_info)
    gst_pad_push_event (GST_BASE_TRANSFORM_SINK_PAD (self),
        gst_event_new_reconfigure ());
}

/* A rebuild drops what the core holds: finish those frames first, with the
 * path they had. */
static void
gst_disstab_take_pending (GstDisstabState * state)
{
  state->stabilizer->drain ();
  while (std::optional < disstab::FrameResult > r = state->stabilizer->pop ())
    state->ready.push_back (std::move (*r));
}

/* Flush, or after a drain: what is still held is stale. */
static void
gst_disstab_forget (GstDisstab * self)
{
  self->state->drop_held ();
  self->state->last_pts = GST_CLOCK_TIME_NONE;
  self->state->frames_lost = false;
  if (self->state->stabilizer)
    self->state->stabilizer->reset ();
}

/* Frame boundary: build the core, or hand it changed settings. */
static void
gst_disstab_apply_settings (GstDisstab * self)
{
  GstDisstabState *state = self->state;
  disstab::StabilizerConfig config;
  gboolean dirty;

  GST_OBJECT_LOCK (self);
  dirty = self->settings.dirty || !state->stabilizer;
  config = settings_to_config (&self->settings);
  state->post_messages = self->settings.post_messages;
  self->settings.dirty = FALSE;
  GST_OBJECT_UNLOCK (self);

  if (!dirty)
    return;

  if (!state->stabilizer) {
    state->stabilizer =
        std::make_unique < disstab::Stabilizer > (config, make_logger (self));
  } else {
    if (disstab::needs_rebuild (state->stabilizer->config (), config))
      gst_disstab_take_pending (state);
    state->stabilizer->configure (config);
  }
  gst_disstab_update_latency (self);
}

static void
gst_disstab_post_motion (GstDisstab * self, const disstab::FrameResult & r,
    GstBuffer * buf)
{
  const GstSegment *segment = &GST_BASE_TRANSFORM (self)->segment;
  const GstClockTime pts = GST_BUFFER_PTS (buf);
  GstClockTime stream_time = GST_CLOCK_TIME_NONE;
  GstClockTime running_time = GST_CLOCK_TIME_NONE;
  GstStructure *s;

  if (segment->format == GST_FORMAT_TIME && GST_CLOCK_TIME_IS_VALID (pts)) {
    stream_time = gst_segment_to_stream_time (segment, GST_FORMAT_TIME, pts);
    running_time = gst_segment_to_running_time (segment, GST_FORMAT_TIME, pts);
  }

  s = gst_structure_new ("disstab",
      "timestamp", G_TYPE_UINT64, (guint64) pts,
      "stream-time", G_TYPE_UINT64, (guint64) stream_time,
      "running-time", G_TYPE_UINT64, (guint64) running_time,
      "dx", G_TYPE_DOUBLE, r.estimate.motion.dx_px,
      "dy", G_TYPE_DOUBLE, r.estimate.motion.dy_px,
      "dtheta", G_TYPE_DOUBLE, disstab::deg_from_rad (r.estimate.motion.angle_rad),
      "confidence", G_TYPE_DOUBLE, r.estimate.confidence,
      "correction-x", G_TYPE_DOUBLE, r.correction.dx_px,
      "correction-y", G_TYPE_DOUBLE, r.correction.dy_px,
      "correction-theta", G_TYPE_DOUBLE, disstab::deg_from_rad (r.correction.angle_rad),
      "path-x", G_TYPE_DOUBLE, r.raw_path.dx_px,
      "path-y", G_TYPE_DOUBLE, r.raw_path.dy_px,
      "path-theta", G_TYPE_DOUBLE, disstab::deg_from_rad (r.raw_path.angle_rad),
      "smoothed-x", G_TYPE_DOUBLE, r.smoothed_path.dx_px,
      "smoothed-y", G_TYPE_DOUBLE, r.smoothed_path.dy_px,
      "smoothed-theta", G_TYPE_DOUBLE,
      disstab::deg_from_rad (r.smoothed_path.angle_rad),
      "zoom", G_TYPE_DOUBLE, r.zoom,
      "dzoom", G_TYPE_DOUBLE, r.estimate.scale,
      "analysed", G_TYPE_BOOLEAN, (gboolean) r.analysed,
      "reanchored", G_TYPE_BOOLEAN, (gboolean) r.reanchored,
      "limited", G_TYPE_BOOLEAN, (gboolean) r.limited, NULL);
  gst_element_post_message (GST_ELEMENT (self),
      gst_message_new_element (GST_OBJECT (self), s));
}

/* The applied correction for downstream, in the meta's normalised
 * coordinates (src/warp/normalised_matrix.hpp). transform_meta dropped
 * upstream's, which described the frame before this warp. */
static void
gst_disstab_add_transform_meta (GstBuffer * buf, const disstab::FrameResult & r)
{
  const std::array < double, 16 > m =
      disstab::normalised_matrix (r.applied (), r.size);
  GstVideoAffineTransformationMeta *meta =
      gst_buffer_add_video_affine_transformation_meta (buf);

  for (int i = 0; i < 16; i++)
    meta->matrix[i] = (gfloat) m[i];
}

/* Emits the oldest held frame if its result is known: the base class maps
 * it and a pool buffer and calls transform_frame with state->current. */
static GstFlowReturn
gst_disstab_emit_ready_frame (GstDisstab * self, GstBuffer ** outbuf)
{
  GstBaseTransform *trans = GST_BASE_TRANSFORM (self);
  GstDisstabState *state = self->state;
  std::optional < disstab::FrameResult > result;
  GstFlowReturn ret;

  if (!state->ready.empty ()) {
    result = std::move (state->ready.front ());
    state->ready.pop_front ();
  } else if (state->stabilizer) {
    result = state->stabilizer->pop ();
  }
  if (!result)
    return GST_FLOW_OK;
  if (state->held.empty ())
    throw std::logic_error ("stabilizer returned more results than frames");

  state->current = *result;
  trans->queued_buf = state->held.front ();
  state->held.pop_front ();
  ret = GST_BASE_TRANSFORM_CLASS (parent_class)->generate_output (trans,
      outbuf);
  if (ret == GST_FLOW_OK && *outbuf != NULL)
    gst_disstab_add_transform_meta (*outbuf, *result);
  if (ret == GST_FLOW_OK && *outbuf != NULL && state->post_messages)
    gst_disstab_post_motion (self, *result, *outbuf);
  return ret;
}

static GstFlowReturn
gst_disstab_generate_output (GstBaseTransform * trans, GstBuffer ** outbuf)
{
  GstDisstab *self = GST_DISSTAB (trans);
  GstFlowReturn ret = GST_FLOW_ERROR;

  *outbuf = NULL;
  guarded (self, [&] { ret = gst_disstab_emit_ready_frame (self, outbuf); });
  return ret;
}

/* Were frames lost between the last frame analysed and @buf? Then the
 * motion across the hole is not one frame's motion (a 6-frame gap of a pan
 * looks like one huge jump): the path restarts instead. Lost means dropped
 * by our QoS or announced by a GAP event; going back in time (a looping
 * source, a new segment without a flush); or, with a known frame rate, a
 * PTS step of more than 1.5 frame durations (capture jitter stays well
 * under that, one lost frame is 2). Without a frame rate a late frame and
 * a lost one cannot be told apart from timestamps. */
static bool
gst_disstab_detect_gap (GstDisstab * self, GstBuffer * buf)
{
  GstDisstabState *state = self->state;
  const GstClockTime pts = GST_BUFFER_PTS (buf);
  const GstClockTime last = state->last_pts;
  const gint fps_n = GST_VIDEO_INFO_FPS_N (&state->info);
  const gint fps_d = GST_VIDEO_INFO_FPS_D (&state->info);
  bool gap = state->frames_lost;

  if (gap)
    GST_DEBUG_OBJECT (self, "frames dropped before %" GST_TIME_FORMAT,
        GST_TIME_ARGS (pts));
  state->frames_lost = false;
  state->last_pts = pts;
  /* transform-input: the file has the path across the hole, nothing is
   * measured across it */
  if (!state->stabilizer->config ().transform_input.empty ())
    return false;
  if (!GST_CLOCK_TIME_IS_VALID (pts) || !GST_CLOCK_TIME_IS_VALID (last))
    return gap;
  if (pts < last) {
    GST_DEBUG_OBJECT (self, "PTS went back from %" GST_TIME_FORMAT " to %"
        GST_TIME_FORMAT, GST_TIME_ARGS (last), GST_TIME_ARGS (pts));
    return true;
  }
  if (fps_n > 0 && fps_d > 0 && pts - last >
      gst_util_uint64_scale (3 * GST_SECOND, fps_d, 2 * (guint64) fps_n)) {
    GST_DEBUG_OBJECT (self, "PTS gap of %" GST_TIME_FORMAT " before %"
        GST_TIME_FORMAT, GST_TIME_ARGS (pts - last), GST_TIME_ARGS (pts));
    return true;
  }
  return gap;
}

/* Hands the luma (or packed RGB) plane of @buf to the core. FALSE: @buf is
 * not a frame of the negotiated caps (too small for them, or a video meta
 * that does not fit); nothing was analysed. */
static bool
gst_disstab_analyse (GstDisstab * self, GstBuffer * buf)
{
  GstDisstabState *state = self->state;
  GstVideoFrame frame;

  if (!gst_video_frame_map (&frame, &state->info, buf, GST_MAP_READ))
    return false;
  try {
    gst_disstab_apply_settings (self);
    /* is_discont stays set until a buffer is output, so only the buffer's
     * own flag (or a gap before it) starts a new trajectory; the held
     * frames keep theirs */
    if (gst_disstab_detect_gap (self, buf) || GST_BUFFER_IS_DISCONT (buf))
      state->stabilizer->discontinuity ();
    state->stabilizer->push (plane_view (state, &frame, 0), state->luma,
        GST_BUFFER_PTS_IS_VALID (buf) ? (std::int64_t) GST_BUFFER_PTS (buf) :
        -1);
  } catch (...) {
    gst_video_frame_unmap (&frame);
    throw;
  }
  gst_video_frame_unmap (&frame);
  return true;
}

static GstFlowReturn
gst_disstab_submit_input_buffer (GstBaseTransform * trans,
    gboolean is_discont, GstBuffer * input)
{
  GstDisstab *self = GST_DISSTAB (trans);
  GstBuffer *buf;
  GstFlowReturn ret;

  /* the base class negotiates and does QoS, then stashes the buffer */
  ret = GST_BASE_TRANSFORM_CLASS (parent_class)->submit_input_buffer (trans,
      is_discont, input);
  /* nothing queued: QoS dropped the frame; the next one starts a new path */
  if (ret == GST_BASE_TRANSFORM_FLOW_DROPPED
      || (ret == GST_FLOW_OK && trans->queued_buf == NULL))
    self->state->frames_lost = true;
  if (ret != GST_FLOW_OK || trans->queued_buf == NULL)
    return ret;
  buf = trans->queued_buf;
  trans->queued_buf = NULL;

  if (trans->segment.format == GST_FORMAT_TIME
      && GST_BUFFER_PTS_IS_VALID (buf)) {
    GstClockTime stream_time = gst_segment_to_stream_time (&trans->segment,
        GST_FORMAT_TIME, GST_BUFFER_PTS (buf));
    if (GST_CLOCK_TIME_IS_VALID (stream_time))
      gst_object_sync_values (GST_OBJECT (self), stream_time);
  }

  bool analysed = false;
  if (!guarded (self, [&] { analysed = gst_disstab_analyse (self, buf); })) {
    gst_buffer_unref (buf);
    return GST_FLOW_ERROR;
  }
  if (!analysed) {
    /* an upstream bug, not a reason to stop a live stream: dropped like
     * GstVideoFilter drops it, and the path restarts after the hole */
    GST_WARNING_OBJECT (self, "invalid video buffer of %" G_GSIZE_FORMAT
        " bytes for %dx%d %s (%" G_GSIZE_FORMAT " bytes), dropped",
        gst_buffer_get_size (buf), GST_VIDEO_INFO_WIDTH (&self->state->info),
        GST_VIDEO_INFO_HEIGHT (&self->state->info),
        GST_VIDEO_INFO_NAME (&self->state->info),
        GST_VIDEO_INFO_SIZE (&self->state->info));
    if (!self->state->invalid_buffer_posted) {
      self->state->invalid_buffer_posted = true;
      GST_ELEMENT_WARNING (self, STREAM, FORMAT,
          ("Invalid video buffers received: dropped"),
          ("a buffer of %" G_GSIZE_FORMAT " bytes is not a %dx%d %s frame "
              "(%" G_GSIZE_FORMAT " bytes)", gst_buffer_get_size (buf),
              GST_VIDEO_INFO_WIDTH (&self->state->info),
              GST_VIDEO_INFO_HEIGHT (&self->state->info),
              GST_VIDEO_INFO_NAME (&self->state->info),
              GST_VIDEO_INFO_SIZE (&self->state->info)));
    }
    self->state->frames_lost = true;
    gst_buffer_unref (buf);
    return GST_FLOW_OK;
  }
  self->state->held.push_back (buf);
  return GST_FLOW_OK;
}

/* The core renders the frame: warp, border policy, mosaic. */
static void
gst_disstab_warp (GstDisstabState * state, GstVideoFrame * in,
    GstVideoFrame * out)
{
  state->src_planes.resize (state->planes.size ());
  state->dst_planes.resize (state->planes.size ());
  for (guint p = 0; p < state->planes.size (); p++) {
    state->src_planes[p] = plane_view (state, in, p);
    state->dst_planes[p] = plane_view (state, out, p);
  }
  state->stabilizer->render (state->current, state->src_planes,
      state->dst_planes, state->plane_formats);
}

static GstFlowReturn
gst_disstab_transform_frame (GstVideoFilter * filter, GstVideoFrame * in,
    GstVideoFrame * out)
{
  GstDisstab *self = GST_DISSTAB (filter);

  if (!guarded (self, [&] { gst_disstab_warp (self->state, in, out); }))
    return GST_FLOW_ERROR;
  return GST_FLOW_OK;
}

/* Metas of the input buffer, on the output. A warped frame no longer
 * matches metas that locate things in the picture (tagged "orientation" or
 * "size": regions of interest, overlays...), and upstream's affine
 * transformation describes the frame before this warp (ours replaces it):
 * those are dropped. Everything else goes the GstVideoFilter way (untagged
 * and "video"-only metas are copied); an unwarped frame keeps its
 * geometry metas too. */
static gboolean
gst_disstab_transform_meta (GstBaseTransform * trans, GstBuffer * outbuf,
    GstMeta * meta, GstBuffer * inbuf)
{
  GstDisstab *self = GST_DISSTAB (trans);
  const GType api = meta->info->api;
  const bool warped = !self->state->current.applied ().is_identity ();
  const gchar *const *tags = gst_meta_api_type_get_tags (api);

  if (api == GST_VIDEO_AFFINE_TRANSFORMATION_META_API_TYPE)
    return FALSE;
  if (warped && (gst_meta_api_type_has_tag (api,
              g_quark_from_static_string (GST_META_TAG_VIDEO_ORIENTATION_STR))
          || gst_meta_api_type_has_tag (api,
              g_quark_from_static_string (GST_META_TAG_VIDEO_SIZE_STR))))
    return FALSE;
  if (!warped && tags) {
    /* video, orientation, size and colorspace describe the picture, which
     * is unchanged */
    static const gchar *const picture[] = { GST_META_TAG_VIDEO_STR,
      GST_META_TAG_VIDEO_ORIENTATION_STR, GST_META_TAG_VIDEO_SIZE_STR,
      GST_META_TAG_VIDEO_COLORSPACE_STR, NULL
    };
    bool all_picture = true;

    for (const gchar * const *t = tags; *t; t++)
      all_picture = all_picture && g_strv_contains (picture, *t);
    if (all_picture)
      return TRUE;
  }
  return GST_BASE_TRANSFORM_CLASS (parent_class)->transform_meta (trans,
      outbuf, meta, inbuf);
}

/* Pushes every frame whose result is known, oldest first. */
static GstFlowReturn
gst_disstab_push_ready (GstDisstab * self)
{
  GstBaseTransform *trans = GST_BASE_TRANSFORM (self);
  GstFlowReturn ret = GST_FLOW_OK;

  while (ret == GST_FLOW_OK) {
    GstBuffer *out = NULL;

    ret = gst_disstab_generate_output (trans, &out);
    if (out == NULL)
      break;
    if (ret == GST_FLOW_OK)
      ret = gst_pad_push (trans->srcpad, out);
    else
      gst_buffer_unref (out);
  }
  return ret;
}

/* A GAP event: nothing for a while. The held frames are finished with the
 * path they have and go out before the event (which would otherwise
 * overtake them downstream); the next frame starts a new path. */
static void
gst_disstab_gap (GstDisstab * self)
{
  self->state->frames_lost = true;
  if (!self->state->stabilizer || self->state->held.empty ())
    return;
  if (guarded (self, [&] { self->state->stabilizer->discontinuity (); }))
    gst_disstab_push_ready (self);
}

/* EOS or new caps: push out every held frame, oldest first. */
static GstFlowReturn
gst_disstab_drain (GstDisstab * self)
{
  GstFlowReturn ret;

  if (!self->state->stabilizer)
    return GST_FLOW_OK;
  if (!guarded (self, [&] { self->state->stabilizer->drain (); }))
    return GST_FLOW_ERROR;

  ret = gst_disstab_push_ready (self);
  GST_DEBUG_OBJECT (self, "drained: %s", gst_flow_get_name (ret));
  /* whatever follows starts afresh; frames a failed push left behind have
   * nowhere to go */
  guarded (self, [&] { gst_disstab_forget (self); });
  return ret;
}

static gboolean
gst_disstab_sink_event (GstBaseTransform * trans, GstEvent * event)
{
  GstDisstab *self = GST_DISSTAB (trans);

  switch (GST_EVENT_TYPE (event)) {
    case GST_EVENT_EOS:
      gst_disstab_drain (self);
      break;
    case GST_EVENT_CAPS:{
      /* the held frames go out in the caps they came in */
      GstCaps *current = gst_pad_get_current_caps (trans->sinkpad);
      GstCaps *caps;

      gst_event_parse_caps (event, &caps);
      if (current && !gst_caps_is_equal (current, caps))
        gst_disstab_drain (self);
      gst_clear_caps (&current);
      break;
    }
    case GST_EVENT_FLUSH_STOP:
      guarded (self, [&] { gst_disstab_forget (self); });
      break;
    case GST_EVENT_GAP:
      gst_disstab_gap (self);
      break;
    default:
      break;
  }
  return GST_BASE_TRANSFORM_CLASS (parent_class)->sink_event (trans, event);
}

static gboolean
gst_disstab_query (GstBaseTransform * trans, GstPadDirection direction,
    GstQuery * query)
{
  GstDisstab *self = GST_DISSTAB (trans);
  GstClockTime min, max, extra = 0;
  gboolean live;

  if (!GST_BASE_TRANSFORM_CLASS (parent_class)->query (trans, direction,
          query))
    return FALSE;
  if (direction != GST_PAD_SRC || GST_QUERY_TYPE (query) != GST_QUERY_LATENCY)
    return TRUE;

  /* rounded up, and not frames x a rounded frame duration: 3 frames at 30/1
   * are exactly 100 ms. Without a frame rate (0/1) it cannot be expressed. */
  GST_OBJECT_LOCK (self);
  if (self->latency_frames > 0 && self->fps_n > 0)
    extra = gst_util_uint64_scale_int_ceil (self->latency_frames * GST_SECOND,
        self->fps_d, self->fps_n);
  GST_OBJECT_UNLOCK (self);

  gst_query_parse_latency (query, &live, &min, &max);
  min += extra;
  if (GST_CLOCK_TIME_IS_VALID (max))
    max += extra;
  gst_query_set_latency (query, live, min, max);
  GST_DEBUG_OBJECT (self, "latency: min %" GST_TIME_FORMAT " max %"
      GST_TIME_FORMAT, GST_TIME_ARGS (min), GST_TIME_ARGS (max));
  return TRUE;
}

/* Held frames keep upstream buffers: ask for that many more. */
static gboolean
gst_disstab_propose_allocation (GstBaseTransform * trans,
    GstQuery * decide_query, GstQuery * query)
{
  GstDisstab *self = GST_DISSTAB (trans);
  guint extra;

  if (!GST_BASE_TRANSFORM_CLASS (parent_class)->propose_allocation (trans,
          decide_query, query))
    return FALSE;

  GST_OBJECT_LOCK (self);
  extra = self->latency_frames;
  GST_OBJECT_UNLOCK (self);

  for (guint i = 0; extra > 0 && i < gst_query_get_n_allocation_pools (query);
      i++) {
    GstBufferPool *pool;
    guint size, min, max;

    gst_query_parse_nth_allocation_pool (query, i, &pool, &size, &min, &max);
    gst_query_set_nth_allocation_pool (query, i, pool, size, min + extra,
        max == 0 ? 0 : max + extra);
    if (pool)
      gst_object_unref (pool);
  }
  return TRUE;
}

static gboolean
gst_disstab_set_framerate (GstDisstab * self, const GstVideoInfo * info)
{
  GST_OBJECT_LOCK (self);
  self->fps_n = GST_VIDEO_INFO_FPS_D (info) > 0 ?
      MAX (GST_VIDEO_INFO_FPS_N (info), 0) : 0;
  self->fps_d = GST_VIDEO_INFO_FPS_D (info);
  GST_OBJECT_UNLOCK (self);
  return TRUE;
}

static gboolean
gst_disstab_set_info (GstVideoFilter * filter, GstCaps *,
    GstVideoInfo * in_info, GstCaps *, GstVideoInfo *)
{
  GstDisstab *self = GST_DISSTAB (filter);
  GstDisstabState *state = self->state;

  /* renegotiating the same caps keeps the trajectory */
  if (state->have_info && gst_video_info_is_equal (&state->info, in_info))
    return TRUE;

  return guarded (self, [&] {
    state->planes = describe_planes (in_info);
    state->plane_formats.clear ();
    for (const PlaneLayout & p:state->planes)
      state->plane_formats.push_back (p.format);
    state->luma = luma_source (in_info);
    gst_disstab_forget (self);
    state->info = *in_info;
    state->have_info = true;
    state->warning_posted = false;
    state->invalid_buffer_posted = false;
  }) && gst_disstab_set_framerate (self, in_info);
}

static gboolean
gst_disstab_start (GstBaseTransform * trans)
{
  GstDisstab *self = GST_DISSTAB (trans);

  /* built now so that the LATENCY query is right before the first frame */
  return guarded (self, [&] { gst_disstab_apply_settings (self); });
}

static gboolean
gst_disstab_stop (GstBaseTransform * trans)
{
  GstDisstab *self = GST_DISSTAB (trans);

  self->state->drop_held ();
  self->state->stabilizer.reset ();
  self->state->have_info = false;
  self->state->warning_posted = false;
  return TRUE;
}

template < typename T > static void
update_if_changed (T * field, T value, gboolean * dirty)
{
  if (*field != value) {
    *field = value;
    *dirty = TRUE;
  }
}

static void
gst_disstab_set_property (GObject * object, guint prop_id,
    const GValue * value, GParamSpec * pspec)
{
  GstDisstab *self = GST_DISSTAB (object);
  GstDisstabSettings *s = &self->settings;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_METHOD:
      update_if_changed (&s->method,
          (GstDisstabMethod) g_value_get_enum (value), &s->dirty);
      break;
    case PROP_SMOOTHER:
      update_if_changed (&s->smoother,
          (GstDisstabSmoother) g_value_get_enum (value), &s->dirty);
      break;
    case PROP_LOOKAHEAD:
      update_if_changed (&s->lookahead, g_value_get_uint (value), &s->dirty);
      break;
    case PROP_ANALYSIS_SCALE:
      update_if_changed (&s->analysis_scale, g_value_get_double (value),
          &s->dirty);
      break;
    case PROP_KALMAN_PROCESS_NOISE:
      update_if_changed (&s->kalman_process_noise, g_value_get_double (value),
          &s->dirty);
      break;
    case PROP_KALMAN_MEASUREMENT_NOISE:
      update_if_changed (&s->kalman_measurement_noise,
          g_value_get_double (value), &s->dirty);
      break;
    case PROP_POST_MESSAGES:
      /* read at every frame, no reconfiguration needed */
      s->post_messages = g_value_get_boolean (value);
      break;
    case PROP_COMPENSATION:
      update_if_changed (&s->compensation,
          (GstDisstabCompensation) g_value_get_enum (value), &s->dirty);
      break;
    case PROP_MAX_SHIFT_X:
      update_if_changed (&s->max_shift_x, g_value_get_double (value),
          &s->dirty);
      break;
    case PROP_MAX_SHIFT_Y:
      update_if_changed (&s->max_shift_y, g_value_get_double (value),
          &s->dirty);
      break;
    case PROP_MAX_ANGLE:
      update_if_changed (&s->max_angle, g_value_get_double (value), &s->dirty);
      break;
    case PROP_KMEANS_FLOW:
      update_if_changed (&s->kmeans_flow,
          (GstDisstabFlow) g_value_get_enum (value), &s->dirty);
      break;
    case PROP_BORDER:
      update_if_changed (&s->border,
          (GstDisstabBorder) g_value_get_enum (value), &s->dirty);
      break;
    case PROP_ZOOM_PERCENT:
      update_if_changed (&s->zoom_percent, g_value_get_double (value),
          &s->dirty);
      break;
    case PROP_ZOOM_SPEED:
      update_if_changed (&s->zoom_speed, g_value_get_double (value),
          &s->dirty);
      break;
    case PROP_MOTION_MODEL:
      update_if_changed (&s->motion_model,
          (GstDisstabMotionModel) g_value_get_enum (value), &s->dirty);
      break;
    case PROP_ROTATION:
      /* the alias: false is translation; true leaves rigid and similarity
       * alone and turns translation into rigid */
      if (!g_value_get_boolean (value))
        update_if_changed (&s->motion_model,
            GST_DISSTAB_MOTION_MODEL_TRANSLATION, &s->dirty);
      else if (s->motion_model == GST_DISSTAB_MOTION_MODEL_TRANSLATION)
        update_if_changed (&s->motion_model, GST_DISSTAB_MOTION_MODEL_RIGID,
            &s->dirty);
      break;
    case PROP_TRIPOD:
      update_if_changed (&s->tripod, g_value_get_boolean (value), &s->dirty);
      break;
    case PROP_TRANSFORM_FILE:
    case PROP_TRANSFORM_INPUT:
    case PROP_TRANSFORM_INPUT_MODE:
      /* files are opened when the element starts */
      if (GST_STATE (self) > GST_STATE_READY) {
        GST_WARNING_OBJECT (self, "%s can only be set in the NULL or READY "
            "state; ignored", g_param_spec_get_name (pspec));
        break;
      }
      if (prop_id == PROP_TRANSFORM_INPUT_MODE) {
        s->transform_input_mode =
            (GstDisstabTransformInputMode) g_value_get_enum (value);
      } else {
        gchar **field = prop_id == PROP_TRANSFORM_FILE ?
            &s->transform_file : &s->transform_input;
        const gchar *path = g_value_get_string (value);

        g_free (*field);
        *field = path && *path ? g_strdup (path) : NULL;
      }
      s->dirty = TRUE;
      break;
    case PROP_THREADS:
      update_if_changed (&s->threads, g_value_get_uint (value), &s->dirty);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_disstab_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  GstDisstab *self = GST_DISSTAB (object);
  const GstDisstabSettings *s = &self->settings;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_METHOD:
      g_value_set_enum (value, s->method);
      break;
    case PROP_SMOOTHER:
      g_value_set_enum (value, s->smoother);
      break;
    case PROP_LOOKAHEAD:
      g_value_set_uint (value, s->lookahead);
      break;
    case PROP_ANALYSIS_SCALE:
      g_value_set_double (value, s->analysis_scale);
      break;
    case PROP_KALMAN_PROCESS_NOISE:
      g_value_set_double (value, s->kalman_process_noise);
      break;
    case PROP_KALMAN_MEASUREMENT_NOISE:
      g_value_set_double (value, s->kalman_measurement_noise);
      break;
    case PROP_POST_MESSAGES:
      g_value_set_boolean (value, s->post_messages);
      break;
    case PROP_COMPENSATION:
      g_value_set_enum (value, s->compensation);
      break;
    case PROP_MAX_SHIFT_X:
      g_value_set_double (value, s->max_shift_x);
      break;
    case PROP_MAX_SHIFT_Y:
      g_value_set_double (value, s->max_shift_y);
      break;
    case PROP_MAX_ANGLE:
      g_value_set_double (value, s->max_angle);
      break;
    case PROP_KMEANS_FLOW:
      g_value_set_enum (value, s->kmeans_flow);
      break;
    case PROP_BORDER:
      g_value_set_enum (value, s->border);
      break;
    case PROP_ZOOM_PERCENT:
      g_value_set_double (value, s->zoom_percent);
      break;
    case PROP_ZOOM_SPEED:
      g_value_set_double (value, s->zoom_speed);
      break;
    case PROP_MOTION_MODEL:
      g_value_set_enum (value, s->motion_model);
      break;
    case PROP_ROTATION:
      g_value_set_boolean (value,
          s->motion_model != GST_DISSTAB_MOTION_MODEL_TRANSLATION);
      break;
    case PROP_TRIPOD:
      g_value_set_boolean (value, s->tripod);
      break;
    case PROP_TRANSFORM_FILE:
      g_value_set_string (value, s->transform_file);
      break;
    case PROP_TRANSFORM_INPUT:
      g_value_set_string (value, s->transform_input);
      break;
    case PROP_TRANSFORM_INPUT_MODE:
      g_value_set_enum (value, s->transform_input_mode);
      break;
    case PROP_THREADS:
      g_value_set_uint (value, s->threads);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_disstab_finalize (GObject * object)
{
  GstDisstab *self = GST_DISSTAB (object);

  delete self->state;
  self->state = NULL;
  g_free (self->settings.transform_file);
  g_free (self->settings.transform_input);

  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_disstab_class_init (GstDisstabClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  const disstab::StabilizerConfig defaults;
  const GParamFlags flags = (GParamFlags) (G_PARAM_READWRITE |
      G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);
  const GParamFlags tuning = (GParamFlags) (flags | GST_PARAM_CONTROLLABLE);

  gobject_class->set_property = gst_disstab_set_property;
  gobject_class->get_property = gst_disstab_get_property;
  gobject_class->finalize = gst_disstab_finalize;

  g_object_class_install_property (gobject_class, PROP_METHOD,
      g_param_spec_enum ("method", "Method",
          "How the camera motion between consecutive frames is estimated. "
          "A change while playing rebuilds the estimator at the next frame "
          "and restarts the camera path",
          GST_TYPE_DISSTAB_METHOD, (gint) defaults.method, flags));
  g_object_class_install_property (gobject_class, PROP_SMOOTHER,
      g_param_spec_enum ("smoother", "Smoother",
          "How the intended camera path is derived from the measured one "
          "(kalman and moving-average look 'lookahead' frames ahead); "
          "'none' only estimates and reports the motion and passes frames "
          "unchanged. A change while playing takes effect at the next frame "
          "and restarts the camera path",
          GST_TYPE_DISSTAB_SMOOTHER, (gint) defaults.smoother, flags));
  g_object_class_install_property (gobject_class, PROP_LOOKAHEAD,
      g_param_spec_uint ("lookahead", "Look-ahead",
          "Frames held back so the smoother can see ahead, reported as "
          "latency (lookahead x frame duration). moving-average averages "
          "2*lookahead+1 frames and uses at least 1 (the 3-frame boxcar) "
          "even when 0; kalman with 0 is causal, with more a fixed-lag "
          "(RTS) smoother; none ignores it. A change while playing finishes "
          "the held frames, then rebuilds the smoother at the next frame and "
          "restarts the camera path",
          0, 120, (guint) MAX (defaults.lookahead_frames, 0), flags));
  g_object_class_install_property (gobject_class, PROP_ANALYSIS_SCALE,
      g_param_spec_double ("analysis-scale", "Analysis scale",
          "Scale of the frames the motion is estimated on, relative to the "
          "input (smaller is faster and coarser). A change while playing "
          "takes effect at the next frame and restarts the camera path",
          0.05, 1.0, defaults.analysis_scale, flags));
  g_object_class_install_property (gobject_class, PROP_KALMAN_PROCESS_NOISE,
      g_param_spec_double ("kalman-process-noise", "Kalman process noise",
          "Kalman smoother: variance of the random acceleration of the "
          "intended camera path, in (px/frame^2)^2; larger values follow the "
          "measured path more closely. Retunes at the next frame without "
          "restarting the path",
          G_MINDOUBLE, 1e6, defaults.kalman.process_noise, tuning));
  g_object_class_install_property (gobject_class,
      PROP_KALMAN_MEASUREMENT_NOISE,
      g_param_spec_double ("kalman-measurement-noise",
          "Kalman measurement noise",
          "Kalman smoother: variance of the shake around the intended camera "
          "path, in px^2; larger values smooth more. Retunes at the next "
          "frame without restarting the path",
          G_MINDOUBLE, 1e6, defaults.kalman.measurement_noise, tuning));
  g_object_class_install_property (gobject_class, PROP_POST_MESSAGES,
      g_param_spec_boolean ("post-messages", "Post messages",
          "Post a 'disstab' element message with the estimated motion, the "
          "camera path and the applied correction for every output frame",
          FALSE, flags));
  g_object_class_install_property (gobject_class, PROP_COMPENSATION,
      g_param_spec_enum ("compensation", "Compensation",
          "How the camera path is measured: by accumulating the motion "
          "between consecutive frames, or against a reference frame that is "
          "replaced when the view leaves it (no drift). A change while "
          "playing restarts the camera path at the next frame",
          GST_TYPE_DISSTAB_COMPENSATION, (gint) defaults.compensation, flags));
  g_object_class_install_property (gobject_class, PROP_MAX_SHIFT_X,
      g_param_spec_double ("max-shift-x", "Maximum horizontal shift",
          "Largest horizontal correction applied to a frame, in pixels; "
          "-1 for no limit. Applies from the next frame",
          -1.0, 1e5, defaults.limits.max_shift_x_px, tuning));
  g_object_class_install_property (gobject_class, PROP_MAX_SHIFT_Y,
      g_param_spec_double ("max-shift-y", "Maximum vertical shift",
          "Largest vertical correction applied to a frame, in pixels; "
          "-1 for no limit. Applies from the next frame",
          -1.0, 1e5, defaults.limits.max_shift_y_px, tuning));
  g_object_class_install_property (gobject_class, PROP_KMEANS_FLOW,
      g_param_spec_enum ("kmeans-flow", "K-means dense flow",
          "method=kmeans: the dense optical flow that is clustered: farneback "
          "(the paper's), dis (several times cheaper, as accurate after the "
          "Lucas-Kanade refinement unless an object covers a third of the "
          "frame) or dis-fine (about 3x cheaper than farneback and as "
          "accurate). A change while playing rebuilds the estimator at the "
          "next frame and restarts the camera path",
          GST_TYPE_DISSTAB_FLOW, (gint) defaults.kmeans.flow, flags));
  g_object_class_install_property (gobject_class, PROP_MAX_ANGLE,
      g_param_spec_double ("max-angle", "Maximum rotation",
          "Largest rotation correction applied to a frame, in degrees; "
          "-1 for no limit. Applies from the next frame",
          -1.0, 180.0, defaults.limits.max_angle_deg, tuning));

  g_object_class_install_property (gobject_class, PROP_BORDER,
      g_param_spec_enum ("border", "Border",
          "What the output shows where the corrected frame has no source "
          "pixel: black; the nearest edge pixel (replicate) or the frame "
          "mirrored about its edge (reflect); a zoom about the centre that "
          "hides the borders, fixed (crop: zoom-percent, or measured over "
          "the first second when 0) or following the correction at most "
          "zoom-speed percent a frame (adaptive-zoom); or the previous "
          "output frame (fill-previous). Applies from the next frame",
          GST_TYPE_DISSTAB_BORDER, (gint) defaults.border.kind, flags));
  g_object_class_install_property (gobject_class, PROP_ZOOM_PERCENT,
      g_param_spec_double ("zoom-percent", "Zoom percent",
          "border=crop: the fixed zoom in percent (10 magnifies the "
          "corrected frame 1.1x about its centre); 0: automatic, from "
          "max-shift-x/y and max-angle when all three are set, else "
          "measured over the first 30 frames (95th percentile) and then "
          "held. border=adaptive-zoom: the largest zoom (0: 50%). Applies "
          "from the next frame; a change restarts the zoom",
          0.0, 50.0, defaults.border.zoom_percent, flags));
  g_object_class_install_property (gobject_class, PROP_ZOOM_SPEED,
      g_param_spec_double ("zoom-speed", "Zoom speed",
          "border=adaptive-zoom: the largest change of the zoom per frame, "
          "in percent (0.25: from 1.0 to 1.0025), so that it never pumps "
          "visibly. Applies from the next frame",
          0.01, 5.0, defaults.border.zoom_speed_percent, tuning));
  g_object_class_install_property (gobject_class, PROP_MOTION_MODEL,
      g_param_spec_enum ("motion-model", "Motion model",
          "Which camera motion is estimated and corrected: translation only "
          "(the method fits its usual model and only the translation of the "
          "frame centre is kept: the angle is exactly 0 and a roll does not "
          "leak into the translation), rigid (rotation and translation), or "
          "similarity (adds the "
          "zoom where the method fits one: harris; rigid for the others). A "
          "change while playing rebuilds the estimator at the next frame and "
          "restarts the camera path",
          GST_TYPE_DISSTAB_MOTION_MODEL, (gint) defaults.motion_model, flags));
  g_object_class_install_property (gobject_class, PROP_ROTATION,
      g_param_spec_boolean ("rotation", "Rotation",
          "Estimate and correct rotation: false is motion-model=translation; "
          "true turns translation into rigid and leaves rigid and similarity "
          "alone. Reads back whether motion-model is other than translation",
          defaults.motion_model != disstab::MotionModel::Translation, flags));
  g_object_class_install_property (gobject_class, PROP_TRIPOD,
      g_param_spec_boolean ("tripod", "Tripod",
          "Lock the view to a reference frame: no intended motion, every "
          "frame is corrected back onto the reference (measured against it, "
          "as compensation=reference does), the smoother is bypassed (no "
          "latency), and a new reference is taken only when the view is "
          "lost (20% of the frame or 10 degrees away, or a weak estimate). A "
          "change while playing restarts the camera path at the next frame",
          defaults.tripod, flags));
  const GParamFlags ready = (GParamFlags) (G_PARAM_READWRITE |
      G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);
  g_object_class_install_property (gobject_class, PROP_TRANSFORM_FILE,
      g_param_spec_string ("transform-file", "Transform file",
          "Write one CSV line per output frame (timestamp, frame index, "
          "motion, confidence, smoothed and raw path, applied correction "
          "and zoom, normalised by the frame size; docs/transform-format.md) "
          "to this file, truncated when the element starts. NULL/empty: "
          "none. Set in the NULL or READY state",
          NULL, ready));
  g_object_class_install_property (gobject_class, PROP_TRANSFORM_INPUT,
      g_param_spec_string ("transform-input", "Transform input",
          "Read a file written by transform-file and apply it instead of "
          "estimating: the record of each frame is found by timestamp when "
          "the file has them (within 1 ms), else by frame index, and "
          "de-normalised to the current frame size (detect at 480p, apply "
          "at 4K). transform-input-mode says what is taken. Frames without "
          "a record pass uncorrected. Takes precedence over tripod. Set in "
          "the NULL or READY state",
          NULL, ready));
  g_object_class_install_property (gobject_class, PROP_TRANSFORM_INPUT_MODE,
      g_param_spec_enum ("transform-input-mode", "Transform input mode",
          "transform-input: apply the file's corrections as they are "
          "(correction; the zoom too, unless border is crop or "
          "adaptive-zoom, which choose their own) or smooth the file's raw "
          "camera path with this element's smoother (resmooth). Set in the "
          "NULL or READY state",
          GST_TYPE_DISSTAB_TRANSFORM_INPUT_MODE,
          (gint) defaults.transform_input_mode, ready));
  g_object_class_install_property (gobject_class, PROP_THREADS,
      g_param_spec_uint ("threads", "Threads",
          "Threads used for the estimation and the warp of each frame; 0: "
          "all cores. The output is the same for any value. A change takes "
          "effect at the next frame",
          0, 64, (guint) MAX (defaults.threads, 0), flags));

  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);
  gst_element_class_set_static_metadata (element_class, "Video stabilizer",
      "Filter/Effect/Video",
      "Removes camera shake: estimates the motion between frames, smooths "
      "the camera path and warps every frame onto the smoothed path",
      "disstab developers <disstab@example.invalid>");

  trans_class->start = GST_DEBUG_FUNCPTR (gst_disstab_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_disstab_stop);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_disstab_sink_event);
  trans_class->query = GST_DEBUG_FUNCPTR (gst_disstab_query);
  trans_class->propose_allocation =
      GST_DEBUG_FUNCPTR (gst_disstab_propose_allocation);
  trans_class->submit_input_buffer =
      GST_DEBUG_FUNCPTR (gst_disstab_submit_input_buffer);
  trans_class->generate_output = GST_DEBUG_FUNCPTR (gst_disstab_generate_output);
  filter_class->set_info = GST_DEBUG_FUNCPTR (gst_disstab_set_info);
  filter_class->transform_frame =
      GST_DEBUG_FUNCPTR (gst_disstab_transform_frame);
  trans_class->transform_meta = GST_DEBUG_FUNCPTR (gst_disstab_transform_meta);

  gst_type_mark_as_plugin_api (GST_TYPE_DISSTAB_METHOD, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_DISSTAB_SMOOTHER,
      (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_DISSTAB_COMPENSATION,
      (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_DISSTAB_FLOW, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_DISSTAB_BORDER, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_DISSTAB_MOTION_MODEL,
      (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_DISSTAB_TRANSFORM_INPUT_MODE,
      (GstPluginAPIFlags) 0);
}

static void
gst_disstab_init (GstDisstab * self)
{
  const disstab::StabilizerConfig defaults;
  GstDisstabSettings *s = &self->settings;

  s->method = (GstDisstabMethod) defaults.method;
  s->smoother = (GstDisstabSmoother) defaults.smoother;
  s->lookahead = (guint) MAX (defaults.lookahead_frames, 0);
  s->analysis_scale = defaults.analysis_scale;
  s->kalman_process_noise = defaults.kalman.process_noise;
  s->kalman_measurement_noise = defaults.kalman.measurement_noise;
  s->post_messages = FALSE;
  s->compensation = (GstDisstabCompensation) defaults.compensation;
  s->max_shift_x = defaults.limits.max_shift_x_px;
  s->max_shift_y = defaults.limits.max_shift_y_px;
  s->max_angle = defaults.limits.max_angle_deg;
  s->kmeans_flow = (GstDisstabFlow) defaults.kmeans.flow;
  s->border = (GstDisstabBorder) defaults.border.kind;
  s->zoom_percent = defaults.border.zoom_percent;
  s->zoom_speed = defaults.border.zoom_speed_percent;
  s->motion_model = (GstDisstabMotionModel) defaults.motion_model;
  s->tripod = defaults.tripod;
  s->transform_file = NULL;
  s->transform_input = NULL;
  s->transform_input_mode =
      (GstDisstabTransformInputMode) defaults.transform_input_mode;
  s->threads = (guint) MAX (defaults.threads, 0);
  s->dirty = FALSE;
  self->latency_frames = 0;
  self->fps_n = 0;
  self->fps_d = 1;
  self->state = new GstDisstabState ();
}
