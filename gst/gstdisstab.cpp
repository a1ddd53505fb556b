/* disstab: digital video stabilization for GStreamer
 *
 * This library is free software; you can redistribute it and/or
 * modify it under the terms of the GNU Lesser General Public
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
 * smoothed path. By default the path is planned inside a crop budget
 * (#GstDisstab:crop-budget, 8% of each side) and the output is zoomed by
 * that much, so no uncovered area shows (#GstDisstab:border crop);
 * #GstDisstab:border also paints them black, replicates or mirrors the edge,
 * zooms adaptively or fills them from the previous output.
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
#include <new>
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
#include "gstdisstabformat.h"
#include "gstdisstabproperties.h"

GST_DEBUG_CATEGORY_STATIC (gst_disstab_debug);
#define GST_CAT_DEFAULT gst_disstab_debug

static GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE ("sink", GST_PAD_SINK, GST_PAD_ALWAYS,
        GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (GST_DISSTAB_VIDEO_FORMATS)));

static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE ("src", GST_PAD_SRC, GST_PAD_ALWAYS,
        GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (GST_DISSTAB_VIDEO_FORMATS)));

/* *INDENT-OFF* */
/* C++ state, touched by the streaming thread only. */
struct GstDisstabState
{
  std::unique_ptr<disstab::Stabilizer> stabilizer;
  std::deque<GstBuffer *> held; /* frames awaiting a result, oldest first */
  disstab::FrameResult current; /* the frame in transform_frame */
  GstDisstabFormat format;      /* of the negotiated caps */
  /* gst_disstab_warp's plane views, kept so that a frame allocates nothing */
  std::vector<cv::Mat> src_planes, dst_planes;
  GstVideoInfo info;
  bool have_info = false;
  bool post_messages = false;
  bool warning_posted = false;
  /* gap detection (gst_disstab_detect_gap): the PTS of the last frame
   * analysed, and frames lost since (QoS drop, GAP event) */
  GstClockTime last_pts = GST_CLOCK_TIME_NONE;
  bool frames_lost = false;
  bool invalid_buffer_posted = false; /* the warning, once per caps */

  GstDisstabState ()
  {
    gst_video_info_init (&info);
  }
  ~GstDisstabState ()
  {
    drop_held ();
  }

  void drop_held ()
  {
    for (GstBuffer *buf : held)
      gst_buffer_unref (buf);
    held.clear ();
  }
};
/* *INDENT-ON* */

struct _GstDisstab
{
  GstVideoFilter parent;

  GstDisstabSettings settings; /* GST_OBJECT_LOCK */
  gint latency_frames;         /* GST_OBJECT_LOCK, for the LATENCY query */
  gint fps_n, fps_d;           /* GST_OBJECT_LOCK; fps_n 0: unknown */

  GstDisstabState *state;
};

#define gst_disstab_parent_class parent_class
/* GstPreset with GStreamer's own implementation: the presets are a keyfile
 * installed beside the plugin's data (gst/presets/GstDisstab.prs) and users
 * can save their own. */
G_DEFINE_TYPE_WITH_CODE (GstDisstab, gst_disstab, GST_TYPE_VIDEO_FILTER,
                         GST_DEBUG_CATEGORY_INIT (gst_disstab_debug, "disstab",
                             0, "video stabilizer");
                         G_IMPLEMENT_INTERFACE (GST_TYPE_PRESET, NULL));
GST_ELEMENT_REGISTER_DEFINE (disstab, "disstab", GST_RANK_NONE,
    GST_TYPE_DISSTAB);

/* Runs @f, turning any exception into an element error: nothing thrown by
 * the core may unwind through GStreamer's C frames. */
template <typename F>
static bool
guarded (GstDisstab *self, F &&f)
{
  try {
    f ();
    return true;
  } catch (const std::invalid_argument &e) {
    GST_ELEMENT_ERROR (self, LIBRARY, SETTINGS,
        ("Invalid video stabilizer configuration"), ("%s", e.what ()));
  } catch (const disstab::TransformFileError &e) {
    if (e.writing ())
      GST_ELEMENT_ERROR (self, RESOURCE, OPEN_WRITE,
          ("Could not write the transform file"), ("%s", e.what ()));
    else
      GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
          ("Could not read the transform file"), ("%s", e.what ()));
  } catch (const cv::Exception &e) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Video stabilization failed"),
        ("OpenCV: %s", e.what ()));
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Video stabilization failed"),
        ("%s", e.what ()));
  } catch (...) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Video stabilization failed"),
        ("unknown exception"));
  }
  return false;
}

static disstab::Logger
make_logger (GstDisstab *self)
{
  return [self] (disstab::LogLevel level, const std::string &text) {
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

static void
gst_disstab_update_latency (GstDisstab *self)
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

/* Flush, or after a drain: what is still held is stale. */
static void
gst_disstab_forget (GstDisstab *self)
{
  self->state->drop_held ();
  self->state->last_pts = GST_CLOCK_TIME_NONE;
  self->state->frames_lost = false;
  if (self->state->stabilizer)
    self->state->stabilizer->reset ();
}

/* Frame boundary: build the core, or hand it changed settings. */
static void
gst_disstab_apply_settings (GstDisstab *self)
{
  GstDisstabState *state = self->state;
  disstab::StabilizerConfig config;
  gboolean dirty;

  GST_OBJECT_LOCK (self);
  dirty = self->settings.dirty || !state->stabilizer;
  config = self->settings.config;
  state->post_messages = self->settings.post_messages;
  self->settings.dirty = FALSE;
  GST_OBJECT_UNLOCK (self);

  if (!dirty)
    return;

  if (!state->stabilizer) {
    state->stabilizer =
        std::make_unique<disstab::Stabilizer> (config, make_logger (self));
  } else {
    /* a rebuild keeps the frames the core holds (finished with their path) */
    state->stabilizer->configure (config);
  }
  gst_disstab_update_latency (self);
}

static void
gst_disstab_post_motion (GstDisstab *self, const disstab::FrameResult &r,
    GstBuffer *buf)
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

  s = gst_structure_new ("disstab", "timestamp", G_TYPE_UINT64, (guint64)pts,
      "stream-time", G_TYPE_UINT64, (guint64)stream_time, "running-time",
      G_TYPE_UINT64, (guint64)running_time, "dx", G_TYPE_DOUBLE,
      r.estimate.motion.dx_px, "dy", G_TYPE_DOUBLE, r.estimate.motion.dy_px,
      "dtheta", G_TYPE_DOUBLE,
      disstab::deg_from_rad (r.estimate.motion.angle_rad), "confidence",
      G_TYPE_DOUBLE, r.estimate.confidence, "correction-x", G_TYPE_DOUBLE,
      r.correction.dx_px, "correction-y", G_TYPE_DOUBLE, r.correction.dy_px,
      "correction-theta", G_TYPE_DOUBLE,
      disstab::deg_from_rad (r.correction.angle_rad), "path-x", G_TYPE_DOUBLE,
      r.raw_path.dx_px, "path-y", G_TYPE_DOUBLE, r.raw_path.dy_px, "path-theta",
      G_TYPE_DOUBLE, disstab::deg_from_rad (r.raw_path.angle_rad), "smoothed-x",
      G_TYPE_DOUBLE, r.smoothed_path.dx_px, "smoothed-y", G_TYPE_DOUBLE,
      r.smoothed_path.dy_px, "smoothed-theta", G_TYPE_DOUBLE,
      disstab::deg_from_rad (r.smoothed_path.angle_rad), "zoom", G_TYPE_DOUBLE,
      r.zoom, "dzoom", G_TYPE_DOUBLE, r.estimate.scale, "analysed",
      G_TYPE_BOOLEAN, (gboolean)r.analysed, "reanchored", G_TYPE_BOOLEAN,
      (gboolean)r.reanchored, "limited", G_TYPE_BOOLEAN, (gboolean)r.limited,
      NULL);
  gst_element_post_message (GST_ELEMENT (self),
      gst_message_new_element (GST_OBJECT (self), s));
}

/* The applied correction for downstream, in the meta's normalised
 * coordinates (src/warp/normalised_matrix.hpp). transform_meta dropped
 * upstream's, which described the frame before this warp. */
static void
gst_disstab_add_transform_meta (GstBuffer *buf, const disstab::FrameResult &r)
{
  const std::array<double, 16> m =
      disstab::normalised_matrix (r.applied (), r.size);
  GstVideoAffineTransformationMeta *meta =
      gst_buffer_add_video_affine_transformation_meta (buf);

  for (int i = 0; i < 16; i++)
    meta->matrix[i] = (gfloat)m[i];
}

/* Emits the oldest held frame if its result is known: the base class maps
 * it and a pool buffer and calls transform_frame with state->current. */
static GstFlowReturn
gst_disstab_emit_ready_frame (GstDisstab *self, GstBuffer **outbuf)
{
  GstBaseTransform *trans = GST_BASE_TRANSFORM (self);
  GstDisstabState *state = self->state;
  std::optional<disstab::FrameResult> result;
  GstFlowReturn ret;

  if (state->stabilizer)
    result = state->stabilizer->pop ();
  if (!result)
    return GST_FLOW_OK;
  if (state->held.empty ())
    throw std::logic_error ("stabilizer returned more results than frames");

  state->current = *result;
  trans->queued_buf = state->held.front ();
  state->held.pop_front ();
  ret =
      GST_BASE_TRANSFORM_CLASS (parent_class)->generate_output (trans, outbuf);
  if (ret == GST_FLOW_OK && *outbuf != NULL)
    gst_disstab_add_transform_meta (*outbuf, *result);
  if (ret == GST_FLOW_OK && *outbuf != NULL && state->post_messages)
    gst_disstab_post_motion (self, *result, *outbuf);
  return ret;
}

static GstFlowReturn
gst_disstab_generate_output (GstBaseTransform *trans, GstBuffer **outbuf)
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
gst_disstab_detect_gap (GstDisstab *self, GstBuffer *buf)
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
    GST_DEBUG_OBJECT (self,
        "PTS went back from %" GST_TIME_FORMAT " to %" GST_TIME_FORMAT,
        GST_TIME_ARGS (last), GST_TIME_ARGS (pts));
    return true;
  }
  if (fps_n > 0 && fps_d > 0 &&
      pts - last >
          gst_util_uint64_scale (3 * GST_SECOND, fps_d, 2 * (guint64)fps_n)) {
    GST_DEBUG_OBJECT (self,
        "PTS gap of %" GST_TIME_FORMAT " before %" GST_TIME_FORMAT,
        GST_TIME_ARGS (pts - last), GST_TIME_ARGS (pts));
    return true;
  }
  return gap;
}

/* Hands the luma (or packed RGB) plane of @buf to the core. FALSE: @buf is
 * not a frame of the negotiated caps (too small for them, or a video meta
 * that does not fit); nothing was analysed. */
static bool
gst_disstab_analyse (GstDisstab *self, GstBuffer *buf)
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
    state->stabilizer->push (gst_disstab_luma_view (state->format, &frame),
        state->format.luma,
        GST_BUFFER_PTS_IS_VALID (buf) ? (std::int64_t)GST_BUFFER_PTS (buf)
                                      : -1);
  } catch (...) {
    gst_video_frame_unmap (&frame);
    throw;
  }
  gst_video_frame_unmap (&frame);
  return true;
}

static GstFlowReturn
gst_disstab_submit_input_buffer (GstBaseTransform *trans, gboolean is_discont,
    GstBuffer *input)
{
  GstDisstab *self = GST_DISSTAB (trans);
  GstBuffer *buf;
  GstFlowReturn ret;

  /* the base class negotiates and does QoS, then stashes the buffer */
  ret = GST_BASE_TRANSFORM_CLASS (parent_class)
            ->submit_input_buffer (trans, is_discont, input);
  /* nothing queued: QoS dropped the frame; the next one starts a new path */
  if (ret == GST_BASE_TRANSFORM_FLOW_DROPPED ||
      (ret == GST_FLOW_OK && trans->queued_buf == NULL))
    self->state->frames_lost = true;
  if (ret != GST_FLOW_OK || trans->queued_buf == NULL)
    return ret;
  buf = trans->queued_buf;
  trans->queued_buf = NULL;

  if (trans->segment.format == GST_FORMAT_TIME &&
      GST_BUFFER_PTS_IS_VALID (buf)) {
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
    GST_WARNING_OBJECT (self,
        "invalid video buffer of %" G_GSIZE_FORMAT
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
           "(%" G_GSIZE_FORMAT " bytes)",
              gst_buffer_get_size (buf),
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
gst_disstab_warp (GstDisstabState *state, GstVideoFrame *in, GstVideoFrame *out)
{
  const GstDisstabFormat &format = state->format;

  gst_disstab_format_load (format, in, state->src_planes, false);
  gst_disstab_format_load (format, out, state->dst_planes, true);
  state->stabilizer->render (state->current, state->src_planes,
      state->dst_planes, format.plane_formats);
  gst_disstab_format_store (format, state->dst_planes, out);
}

static GstFlowReturn
gst_disstab_transform_frame (GstVideoFilter *filter, GstVideoFrame *in,
    GstVideoFrame *out)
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
gst_disstab_transform_meta (GstBaseTransform *trans, GstBuffer *outbuf,
    GstMeta *meta, GstBuffer *inbuf)
{
  GstDisstab *self = GST_DISSTAB (trans);
  const GType api = meta->info->api;
  const bool warped = !self->state->current.applied ().is_identity ();
  const gchar *const *tags = gst_meta_api_type_get_tags (api);

  if (api == GST_VIDEO_AFFINE_TRANSFORMATION_META_API_TYPE)
    return FALSE;
  if (warped &&
      (gst_meta_api_type_has_tag (api,
           g_quark_from_static_string (GST_META_TAG_VIDEO_ORIENTATION_STR)) ||
          gst_meta_api_type_has_tag (api,
              g_quark_from_static_string (GST_META_TAG_VIDEO_SIZE_STR))))
    return FALSE;
  if (!warped && tags) {
    /* video, orientation, size and colorspace describe the picture, which
     * is unchanged */
    static const gchar *const picture[] = { GST_META_TAG_VIDEO_STR,
      GST_META_TAG_VIDEO_ORIENTATION_STR, GST_META_TAG_VIDEO_SIZE_STR,
      GST_META_TAG_VIDEO_COLORSPACE_STR, NULL };
    bool all_picture = true;

    for (const gchar *const *t = tags; *t; t++)
      all_picture = all_picture && g_strv_contains (picture, *t);
    if (all_picture)
      return TRUE;
  }
  return GST_BASE_TRANSFORM_CLASS (parent_class)
      ->transform_meta (trans, outbuf, meta, inbuf);
}

/* Pushes every frame whose result is known, oldest first. */
static GstFlowReturn
gst_disstab_push_ready (GstDisstab *self)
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
gst_disstab_gap (GstDisstab *self)
{
  self->state->frames_lost = true;
  if (!self->state->stabilizer || self->state->held.empty ())
    return;
  if (guarded (self, [&] { self->state->stabilizer->discontinuity (); }))
    gst_disstab_push_ready (self);
}

/* EOS or new caps: push out every held frame, oldest first. */
static GstFlowReturn
gst_disstab_drain (GstDisstab *self)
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
gst_disstab_sink_event (GstBaseTransform *trans, GstEvent *event)
{
  GstDisstab *self = GST_DISSTAB (trans);

  switch (GST_EVENT_TYPE (event)) {
    case GST_EVENT_EOS:
      gst_disstab_drain (self);
      break;
    case GST_EVENT_CAPS: {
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
gst_disstab_query (GstBaseTransform *trans, GstPadDirection direction,
    GstQuery *query)
{
  GstDisstab *self = GST_DISSTAB (trans);
  GstClockTime min, max, extra = 0;
  gboolean live;

  if (!GST_BASE_TRANSFORM_CLASS (parent_class)->query (trans, direction, query))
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
  GST_DEBUG_OBJECT (self,
      "latency: min %" GST_TIME_FORMAT " max %" GST_TIME_FORMAT,
      GST_TIME_ARGS (min), GST_TIME_ARGS (max));
  return TRUE;
}

/* Held frames keep upstream buffers: ask for that many more. */
static gboolean
gst_disstab_propose_allocation (GstBaseTransform *trans, GstQuery *decide_query,
    GstQuery *query)
{
  GstDisstab *self = GST_DISSTAB (trans);
  guint extra;

  if (!GST_BASE_TRANSFORM_CLASS (parent_class)
           ->propose_allocation (trans, decide_query, query))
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
gst_disstab_set_framerate (GstDisstab *self, const GstVideoInfo *info)
{
  GST_OBJECT_LOCK (self);
  self->fps_n = GST_VIDEO_INFO_FPS_D (info) > 0
                    ? MAX (GST_VIDEO_INFO_FPS_N (info), 0)
                    : 0;
  self->fps_d = GST_VIDEO_INFO_FPS_D (info);
  GST_OBJECT_UNLOCK (self);
  return TRUE;
}

static gboolean
gst_disstab_set_info (GstVideoFilter *filter, GstCaps *, GstVideoInfo *in_info,
    GstCaps *, GstVideoInfo *)
{
  GstDisstab *self = GST_DISSTAB (filter);
  GstDisstabState *state = self->state;

  /* renegotiating the same caps keeps the trajectory */
  if (state->have_info && gst_video_info_is_equal (&state->info, in_info))
    return TRUE;
  /* The template takes any interlace-mode so that such caps get here and
   * the user learns why: warping a frame of two fields as one picture
   * tears them apart (docs/element.md, Caps). */
  if (GST_VIDEO_INFO_IS_INTERLACED (in_info)) {
    GST_ELEMENT_ERROR (self, STREAM, FORMAT,
        ("Interlaced video cannot be stabilized: deinterlace it first "
         "(e.g. with deinterlace before disstab)"),
        ("interlace-mode=%s", gst_video_interlace_mode_to_string (
                                  GST_VIDEO_INFO_INTERLACE_MODE (in_info))));
    return FALSE;
  }

  return guarded (self, [&] {
    state->format = gst_disstab_format_from_info (in_info);
    gst_disstab_forget (self);
    state->info = *in_info;
    state->have_info = true;
    state->warning_posted = false;
    state->invalid_buffer_posted = false;
  }) && gst_disstab_set_framerate (self, in_info);
}

static gboolean
gst_disstab_start (GstBaseTransform *trans)
{
  GstDisstab *self = GST_DISSTAB (trans);

  /* built now so that the LATENCY query is right before the first frame */
  return guarded (self, [&] { gst_disstab_apply_settings (self); });
}

static gboolean
gst_disstab_stop (GstBaseTransform *trans)
{
  GstDisstab *self = GST_DISSTAB (trans);

  self->state->drop_held ();
  self->state->stabilizer.reset ();
  self->state->have_info = false;
  self->state->warning_posted = false;
  return TRUE;
}

static void
gst_disstab_set_property (GObject *object, guint prop_id, const GValue *value,
    GParamSpec *pspec)
{
  GstDisstab *self = GST_DISSTAB (object);

  GST_OBJECT_LOCK (self);
  /* the others (transform files) are taken when the element starts */
  if (!(pspec->flags & GST_PARAM_MUTABLE_PLAYING) &&
      GST_STATE (self) > GST_STATE_READY)
    GST_WARNING_OBJECT (self,
        "%s can only be set in the NULL or READY "
        "state; ignored",
        g_param_spec_get_name (pspec));
  else if (!gst_disstab_settings_set (&self->settings, prop_id, value))
    G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
  GST_OBJECT_UNLOCK (self);
}

static void
gst_disstab_get_property (GObject *object, guint prop_id, GValue *value,
    GParamSpec *pspec)
{
  GstDisstab *self = GST_DISSTAB (object);

  GST_OBJECT_LOCK (self);
  if (!gst_disstab_settings_get (&self->settings, prop_id, value))
    G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
  GST_OBJECT_UNLOCK (self);
}

static void
gst_disstab_finalize (GObject *object)
{
  GstDisstab *self = GST_DISSTAB (object);

  delete self->state;
  self->state = NULL;
  self->settings.~GstDisstabSettings ();

  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_disstab_class_init (GstDisstabClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS (klass);

  gobject_class->set_property = gst_disstab_set_property;
  gobject_class->get_property = gst_disstab_get_property;
  gobject_class->finalize = gst_disstab_finalize;
  gst_disstab_install_properties (gobject_class);

  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);
  gst_element_class_set_static_metadata (element_class, "Video stabilizer",
      "Filter/Effect/Video",
      "Removes camera shake: estimates the motion between frames, smooths "
      "the camera path and warps every frame onto the smoothed path",
      "The disstab developers");

  trans_class->start = GST_DEBUG_FUNCPTR (gst_disstab_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_disstab_stop);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_disstab_sink_event);
  trans_class->query = GST_DEBUG_FUNCPTR (gst_disstab_query);
  trans_class->propose_allocation =
      GST_DEBUG_FUNCPTR (gst_disstab_propose_allocation);
  trans_class->submit_input_buffer =
      GST_DEBUG_FUNCPTR (gst_disstab_submit_input_buffer);
  trans_class->generate_output =
      GST_DEBUG_FUNCPTR (gst_disstab_generate_output);
  filter_class->set_info = GST_DEBUG_FUNCPTR (gst_disstab_set_info);
  filter_class->transform_frame =
      GST_DEBUG_FUNCPTR (gst_disstab_transform_frame);
  trans_class->transform_meta = GST_DEBUG_FUNCPTR (gst_disstab_transform_meta);
}

static void
gst_disstab_init (GstDisstab *self)
{
  new (&self->settings) GstDisstabSettings ();
  self->latency_frames = 0;
  self->fps_n = 0;
  self->fps_d = 1;
  self->state = new GstDisstabState ();
}
