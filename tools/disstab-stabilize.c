/* disstab-stabilize: stabilize a video file with the disstab element, in one
 * command, keeping its audio and other streams as they are.
 *
 *   disstab-stabilize [options] IN OUT
 *
 * Two passes by default (the transform file, docs/transform-format.md):
 *
 *   1. analyse: filesrc ! parsebin, the first video stream ! decodebin !
 *      videoconvert ! disstab smoother=none transform-file=TMP ! fakesink
 *      (the other streams go to fakesinks);
 *   2. apply:   filesrc ! parsebin, the video ! decodebin ! videoconvert !
 *      disstab transform-input=TMP transform-input-mode=resmooth
 *      smoother=planner ! videoconvert ! x264enc/x265enc ! parser ! mux,
 *      every other stream (audio, subtitles) parsed, not decoded ! queue !
 *      the same mux ! filesink. The planner plans the second pass over the
 *      whole recorded camera path, so the output follows what the camera
 *      meant to do over the whole clip, not only what it saw so far (a
 *      disstab without smoother=planner gets lookahead=30 instead).
 *
 * --live runs pass 2 alone, estimating as it goes (the element's causal or
 * look-ahead path, as in a live pipeline).
 *
 * The queues of the streams that are not re-encoded are unbounded. The
 * muxer interleaves by timestamp, so it waits for video while the video
 * branch holds frames (the decoder, disstab's look-ahead, the encoder's
 * rate-control look-ahead: x264's default is 40 frames); the demuxer pushes
 * every stream from one thread, so a full audio queue (a queue's default is
 * 1 s) blocks it and the video never arrives: a deadlock. Unbounded, the
 * audio queue holds what the video branch is behind by, which is bounded
 * by the video branch's own bounded queues.
 */

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <glib/gstdio.h>
#include <gst/gst.h>
#include <gst/video/video.h>

#define TOOL "disstab-stabilize"

typedef enum {
  PASS_ANALYSE, /* pass 1: write the transform file */
  PASS_APPLY,   /* pass 2: read it, resmooth, encode */
  PASS_LIVE,    /* --live: estimate and encode in one pass */
} PassKind;

typedef struct
{
  const gchar *input;
  const gchar *output;
  const gchar *method;
  const gchar *props;
  const gchar *codec;          /* "h264" or "h265" */
  const gchar *preset;         /* the encoder's speed-preset */
  const gchar *transform_keep; /* --transform-file: keep pass 1's file here */
  gdouble crop_percent;        /* < 0: not given */
  gint lookahead;              /* < 0: not given */
  gint quality;                /* < 0: the codec's default CRF */
  gboolean live, preview, quiet;
  gint progress;                     /* -1: no, 0: on a TTY, 1: yes */
  gchar **prop_names, **prop_values; /* --props, parsed */
} Options;

typedef struct
{
  const Options *opt;
  PassKind kind;
  const gchar *transform; /* the transform file of the two passes */
  const gchar *label;     /* "pass 1/2 analyse" ... */
  GMainLoop *loop;
  GstElement *pipeline;
  GstElement *mux;       /* NULL in pass 1 */
  GstElement *video_bin; /* videoconvert ! ... (ghost sink pad) */
  GstPad *video_pad;     /* parsebin's pad of the stabilized stream */
  gboolean have_video;
  gboolean failed;
  gboolean finished; /* EOS reached the sink */
  gint64 start_us;
  /* Written by the streaming thread (a probe on disstab's source pad). */
  gint frames;
  gint64 first_pts, last_pts;
  /* Progress. */
  gboolean tty;
  gint last_decile;
  gint64 last_line_us;
} Pass;

static void
usage (FILE *to)
{
  fprintf (to,
      "usage: " TOOL " [options] IN OUT\n"
      "Stabilize the first video stream of IN into OUT (.mp4, .m4v, .mov or\n"
      ".mkv), re-encoded as H.264 or H.265; audio, subtitles and any other\n"
      "stream are copied as they are (not re-encoded).\n"
      "\n"
      "  --live              one pass, estimating as it goes (default: two\n"
      "                      passes, the second planned over the whole clip)\n"
      "  --method NAME       motion estimator: kmeans, block, phase, harris,\n"
      "                      anisotropy (disstab's method property)\n"
      "  --crop PERCENT      the most of the frame's width and height the\n"
      "                      correction may crop away, 0 to 50 (disstab's\n"
      "                      crop-budget; default: the element's)\n"
      "  --lookahead N       frames the smoother sees ahead (--live; in two\n"
      "                      passes, the second pass's window)\n"
      "  --props \"P=V ...\"   any disstab property (gst-inspect-1.0 "
      "disstab);\n"
      "                      given last, they override the options above\n"
      "  --preview           OUT is a side by side: input left, stabilized\n"
      "                      right, labelled\n"
      "  --codec h264|h265   the video encoder: x264enc (default) or x265enc\n"
      "  --quality CRF       constant quality, lower is better (default: 20\n"
      "                      for h264, 25 for h265)\n"
      "  --speed-preset NAME the encoder's speed preset (default: medium)\n"
      "  --transform-file F  keep the first pass's transform file as F\n"
      "  --progress          print progress even when stderr is not a "
      "terminal\n"
      "                      (plain lines; on a terminal: a bar with an ETA)\n"
      "  --no-progress       no progress\n"
      "  -q, --quiet         print nothing but errors\n"
      "Exit status: 0 done, 1 failed (the message says why), 2 bad usage.\n");
}

static gboolean
ends_with_ci (const gchar *s, const gchar *suffix)
{
  gsize ls = strlen (s), lx = strlen (suffix);
  return ls >= lx && g_ascii_strcasecmp (s + ls - lx, suffix) == 0;
}

/* The muxer for OUT's extension; NULL when there is none we know. */
static const gchar *
muxer_for (const gchar *path)
{
  if (ends_with_ci (path, ".mp4") || ends_with_ci (path, ".m4v"))
    return "mp4mux";
  if (ends_with_ci (path, ".mov"))
    return "qtmux";
  if (ends_with_ci (path, ".mkv"))
    return "matroskamux";
  return NULL;
}

/* --props "name=value name='a value'": split as a shell would, and check
 * every name and value against disstab's properties before anything runs. */
static gboolean
parse_props (Options *opt, GstElement *probe)
{
  gchar **argv = NULL;
  GError *error = NULL;
  gint argc = 0;

  if (opt->props == NULL || *opt->props == '\0')
    return TRUE;
  if (!g_shell_parse_argv (opt->props, &argc, &argv, &error)) {
    g_printerr (TOOL ": --props: %s\n", error->message);
    g_clear_error (&error);
    return FALSE;
  }
  opt->prop_names = g_new0 (gchar *, argc + 1);
  opt->prop_values = g_new0 (gchar *, argc + 1);
  for (gint i = 0; i < argc; i++) {
    const gchar *eq = strchr (argv[i], '=');
    GParamSpec *pspec;
    GValue value = G_VALUE_INIT;

    if (eq == NULL || eq == argv[i]) {
      g_printerr (TOOL ": --props: '%s' is not NAME=VALUE\n", argv[i]);
      g_strfreev (argv);
      return FALSE;
    }
    opt->prop_names[i] = g_strndup (argv[i], eq - argv[i]);
    opt->prop_values[i] = g_strdup (eq + 1);
    pspec = g_object_class_find_property (G_OBJECT_GET_CLASS (probe),
        opt->prop_names[i]);
    if (pspec == NULL || !(pspec->flags & G_PARAM_WRITABLE)) {
      g_printerr (TOOL ": --props: disstab has no property '%s' "
                       "(gst-inspect-1.0 disstab lists them)\n",
          opt->prop_names[i]);
      g_strfreev (argv);
      return FALSE;
    }
    g_value_init (&value, pspec->value_type);
    if (!gst_value_deserialize_with_pspec (&value, opt->prop_values[i],
            pspec)) {
      g_printerr (TOOL ": --props: '%s' is not a valid value of disstab's "
                       "%s",
          opt->prop_values[i], opt->prop_names[i]);
      if (G_IS_PARAM_SPEC_ENUM (pspec)) {
        GEnumClass *klass = G_PARAM_SPEC_ENUM (pspec)->enum_class;
        g_printerr (" (one of:");
        for (guint v = 0; v < klass->n_values; v++)
          g_printerr (" %s", klass->values[v].value_nick);
        g_printerr (")");
      }
      g_printerr ("\n");
      g_value_unset (&value);
      g_strfreev (argv);
      return FALSE;
    }
    g_value_unset (&value);
  }
  g_strfreev (argv);
  return TRUE;
}

static gboolean
has_property (GstElement *element, const gchar *name)
{
  return g_object_class_find_property (G_OBJECT_GET_CLASS (element), name) !=
         NULL;
}

static gboolean
enum_has_nick (GstElement *element, const gchar *property, const gchar *nick)
{
  GParamSpec *pspec =
      g_object_class_find_property (G_OBJECT_GET_CLASS (element), property);
  return pspec && G_IS_PARAM_SPEC_ENUM (pspec) &&
         g_enum_get_value_by_nick (G_PARAM_SPEC_ENUM (pspec)->enum_class,
             nick) != NULL;
}

/* The element of one pass: the tool's defaults, the options, --props, then
 * what the pass itself needs (which nothing overrides). */
static void
configure_disstab (GstElement *stab, const Pass *pass)
{
  const Options *opt = pass->opt;

  if (pass->kind == PASS_APPLY) {
    /* The second pass plans over the whole recorded path: smoother=planner
     * with transform-input-mode=resmooth. A disstab without the planner
     * gets a long fixed-lag window instead (the file knows the future). */
    if (enum_has_nick (stab, "smoother", "planner"))
      gst_util_set_object_arg (G_OBJECT (stab), "smoother", "planner");
    else
      g_object_set (stab, "lookahead", 30, NULL);
  }
  if (opt->method)
    gst_util_set_object_arg (G_OBJECT (stab), "method", opt->method);
  if (opt->lookahead >= 0 && pass->kind != PASS_ANALYSE)
    g_object_set (stab, "lookahead", opt->lookahead, NULL);
  if (opt->crop_percent >= 0 && pass->kind != PASS_ANALYSE) {
    if (has_property (stab, "crop-budget")) {
      g_object_set (stab, "crop-budget", opt->crop_percent / 100.0, NULL);
    } else {
      /* A zoom z about the centre keeps 1/z of each dimension. */
      gdouble keep = 1.0 - opt->crop_percent / 100.0;
      gst_util_set_object_arg (G_OBJECT (stab), "border", "crop");
      g_object_set (stab, "zoom-percent",
          keep > 0.01 ? 100.0 * (1.0 / keep - 1.0) : 9900.0, NULL);
    }
  }
  for (gint i = 0; opt->prop_names && opt->prop_names[i]; i++)
    gst_util_set_object_arg (G_OBJECT (stab), opt->prop_names[i],
        opt->prop_values[i]);
  switch (pass->kind) {
    case PASS_ANALYSE:
      /* Only the measured path is needed: no smoothing, no warp. */
      gst_util_set_object_arg (G_OBJECT (stab), "smoother", "none");
      g_object_set (stab, "transform-file", pass->transform, NULL);
      break;
    case PASS_APPLY:
      g_object_set (stab, "transform-input", pass->transform, NULL);
      gst_util_set_object_arg (G_OBJECT (stab), "transform-input-mode",
          "resmooth");
      break;
    case PASS_LIVE:
      break;
  }
}

static gchar *
format_duration (gdouble seconds)
{
  gint s = (gint)(seconds + 0.5);
  if (s >= 3600)
    return g_strdup_printf ("%d:%02d:%02d", s / 3600, s / 60 % 60, s % 60);
  return g_strdup_printf ("%d:%02d", s / 60, s % 60);
}

/* On a terminal: a bar redrawn in place. Otherwise (--progress) a plain line
 * at every tenth of the clip, and at least every 10 s. */
static gboolean
on_progress_tick (gpointer user_data)
{
  Pass *pass = user_data;
  gint64 duration = -1, now = g_get_monotonic_time ();
  gint frames = g_atomic_int_get (&pass->frames);
  gdouble elapsed = (now - pass->start_us) / 1e6;
  gdouble pos = 0, fraction = -1, fps = elapsed > 0 ? frames / elapsed : 0;
  gchar *eta = NULL, *at = NULL, *total = NULL;

  if (frames > 0)
    pos = (pass->last_pts - pass->first_pts) / (gdouble)GST_SECOND;
  /* Answered upstream, by the demuxer. */
  if (pass->video_pad == NULL ||
      !gst_pad_query_duration (pass->video_pad, GST_FORMAT_TIME, &duration))
    duration = -1;
  if (duration > 0) {
    fraction = pass->finished
                   ? 1.0
                   : CLAMP (pos / (duration / (gdouble)GST_SECOND), 0.0, 1.0);
    total = format_duration (duration / (gdouble)GST_SECOND);
    if (fraction > 0.005)
      eta = format_duration (elapsed * (1.0 - fraction) / fraction);
  }
  at = format_duration (pos);

  if (pass->tty) {
    gchar bar[31];
    gint filled = fraction >= 0 ? (gint)(fraction * 30) : 0;
    for (gint i = 0; i < 30; i++)
      bar[i] = i < filled ? '#' : (fraction >= 0 ? '-' : ' ');
    bar[30] = '\0';
    if (fraction >= 0)
      g_printerr ("\r%s [%s] %3.0f%% %s/%s %5.1f fps ETA %s   ", pass->label,
          bar, 100 * fraction, at, total, fps, eta ? eta : "?");
    else
      g_printerr ("\r%s %s, %d frames, %5.1f fps   ", pass->label, at, frames,
          fps);
  } else {
    gint decile = fraction >= 0 ? (gint)(fraction * 10) : -1;
    if (decile > pass->last_decile ||
        now - pass->last_line_us > 10 * G_USEC_PER_SEC) {
      if (fraction >= 0)
        g_printerr (TOOL
            ": %s: %.0f%% (%s of %s), %d frames, %.1f fps, ETA %s\n",
            pass->label, 100 * fraction, at, total, frames, fps,
            eta ? eta : "?");
      else
        g_printerr (TOOL ": %s: %s, %d frames, %.1f fps\n", pass->label, at,
            frames, fps);
      pass->last_decile = decile;
      pass->last_line_us = now;
    }
  }
  g_free (eta);
  g_free (at);
  g_free (total);
  return G_SOURCE_CONTINUE;
}

static GstPadProbeReturn
on_stabilized_buffer (GstPad *pad, GstPadProbeInfo *info, gpointer user_data)
{
  Pass *pass = user_data;
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER (info);

  (void)pad;
  if (GST_BUFFER_PTS_IS_VALID (buf)) {
    if (g_atomic_int_get (&pass->frames) == 0)
      pass->first_pts = GST_BUFFER_PTS (buf);
    /* Up to the end of this frame: 100% at the last one. */
    pass->last_pts =
        GST_BUFFER_PTS (buf) +
        (GST_BUFFER_DURATION_IS_VALID (buf) ? GST_BUFFER_DURATION (buf) : 0);
  }
  g_atomic_int_inc (&pass->frames);
  return GST_PAD_PROBE_OK;
}

static void
fail (Pass *pass)
{
  pass->failed = TRUE;
  g_main_loop_quit (pass->loop);
}

static GstElement *
make (const gchar *factory)
{
  GstElement *e = gst_element_factory_make (factory, NULL);
  if (e == NULL)
    g_printerr (TOOL ": GStreamer element '%s' not found\n", factory);
  return e;
}

static void
ghost (GstElement *bin, const gchar *element, const gchar *pad_name)
{
  GstElement *e = gst_bin_get_by_name (GST_BIN (bin), element);
  GstPad *pad = gst_element_get_static_pad (e, pad_name);
  gst_element_add_pad (bin, gst_ghost_pad_new (pad_name, pad));
  gst_object_unref (pad);
  gst_object_unref (e);
}

/* The video branch after the decoder, as a bin with a ghost sink pad (and a
 * ghost source pad when it ends in the encoder). */
static GstElement *
make_video_bin (Pass *pass, const GstVideoInfo *vinfo)
{
  const Options *opt = pass->opt;
  /* disstab refuses interlaced caps (it would warp two fields as one
   * picture): deinterlace first. Progressive video (which is what most
   * decoders announce at first, even for an interlaced stream) passes
   * through it untouched, in any format. One frame out per frame in
   * (fields=top), like ffmpeg's yadif by default: the frame count and
   * rate stay those of IN. */
  GString *d =
      g_string_new ("deinterlace name=in fields=top ! videoconvert ! ");
  gboolean deep = GST_VIDEO_INFO_COMP_DEPTH (vinfo, 0) > 8;
  gboolean labels = gst_element_factory_find ("textoverlay") != NULL;
  const gchar *overlay = "textoverlay valignment=top halignment=left "
                         "shaded-background=true font-desc=\"Sans 14\"";
  GError *error = NULL;
  GstElement *bin, *stab;
  GstPad *src;

  if (pass->kind == PASS_ANALYSE) {
    g_string_append (d, "disstab name=stab ! fakesink name=out sync=false");
  } else {
    if (opt->preview) {
      if (!labels && !opt->quiet)
        g_printerr (
            TOOL ": warning: textoverlay not found (Debian: "
                 "gstreamer1.0-x), the preview's halves get no labels\n");
      /* The input half waits for the stabilized one (disstab's look-ahead):
       * unbounded, it holds at most what disstab holds. */
      g_string_append_printf (d,
          "video/x-raw,format=I420 ! tee name=t "
          "t. ! queue max-size-buffers=0 max-size-bytes=0 max-size-time=0 ! "
          "%s%s%s mix.sink_0 "
          "t. ! queue ! disstab name=stab ! %s%s%s mix.sink_1 "
          "compositor name=mix background=black ! videoconvert ! ",
          labels ? overlay : "", labels ? " text=input" : "",
          labels ? " !" : "", labels ? overlay : "",
          labels ? " text=stabilized" : "", labels ? " !" : "");
    } else {
      g_string_append (d, "disstab name=stab ! videoconvert ! ");
    }
    /* 4:2:0, which every player decodes; 10 bits stay 10 bits. */
    g_string_append_printf (d, "video/x-raw,format=%s ! ",
        deep ? "I420_10LE" : "I420");
    if (g_strcmp0 (opt->codec, "h265") == 0)
      g_string_append_printf (d,
          "x265enc speed-preset=%s "
          "option-string=\"crf=%d\" ! h265parse name=out",
          opt->preset, opt->quality >= 0 ? opt->quality : 25);
    else
      g_string_append_printf (d,
          "x264enc speed-preset=%s pass=qual "
          "quantizer=%d ! h264parse name=out",
          opt->preset, opt->quality >= 0 ? opt->quality : 20);
  }

  /* Ghost pads by hand: textoverlay's text_sink is unlinked too. */
  bin = gst_parse_bin_from_description_full (d->str, FALSE, NULL,
      GST_PARSE_FLAG_FATAL_ERRORS, &error);
  if (bin == NULL) {
    g_printerr (TOOL ": cannot build the video branch: %s\n" TOOL
                     ": it was: %s\n",
        error->message, d->str);
    g_clear_error (&error);
    g_string_free (d, TRUE);
    return NULL;
  }
  g_string_free (d, TRUE);
  ghost (bin, "in", "sink");
  if (pass->kind != PASS_ANALYSE)
    ghost (bin, "out", "src");

  stab = gst_bin_get_by_name (GST_BIN (bin), "stab");
  configure_disstab (stab, pass);
  src = gst_element_get_static_pad (stab, "src");
  gst_pad_add_probe (src, GST_PAD_PROBE_TYPE_BUFFER, on_stabilized_buffer, pass,
      NULL);
  gst_object_unref (src);
  gst_object_unref (stab);
  if (opt->preview && pass->kind != PASS_ANALYSE) {
    GstElement *mix = gst_bin_get_by_name (GST_BIN (bin), "mix");
    GstPad *right = gst_element_get_static_pad (mix, "sink_1");
    g_object_set (right, "xpos", GST_VIDEO_INFO_WIDTH (vinfo), NULL);
    gst_object_unref (right);
    gst_object_unref (mix);
  }
  return bin;
}

/* decodebin's decoded pad: the video branch goes in here, now that the
 * decoded format (its depth, its width for the preview) is known. */
static void
on_decoded_pad (GstElement *decodebin, GstPad *pad, gpointer user_data)
{
  Pass *pass = user_data;
  GstCaps *caps = gst_pad_get_current_caps (pad);
  GstVideoInfo vinfo;
  GstPad *sink;

  (void)decodebin;
  if (caps == NULL)
    caps = gst_pad_query_caps (pad, NULL);
  if (pass->video_bin != NULL || !gst_video_info_from_caps (&vinfo, caps)) {
    gst_caps_unref (caps);
    return;
  }
  gst_caps_unref (caps);
  pass->video_bin = make_video_bin (pass, &vinfo);
  if (pass->video_bin == NULL) {
    fail (pass);
    return;
  }
  sink = gst_element_get_static_pad (pass->video_bin, "sink");
  gst_bin_add (GST_BIN (pass->pipeline), pass->video_bin);
  if (pass->mux) {
    GstPad *bin_src = gst_element_get_static_pad (pass->video_bin, "src");
    GstPad *mux_pad = g_object_get_data (G_OBJECT (pass->mux), "video-pad");
    if (gst_pad_link (bin_src, mux_pad) != GST_PAD_LINK_OK) {
      g_printerr (TOOL ": cannot link the encoded video into %s\n",
          GST_OBJECT_NAME (pass->mux));
      fail (pass);
    }
    gst_object_unref (bin_src);
  }
  gst_element_sync_state_with_parent (pass->video_bin);
  if (gst_pad_link (pad, sink) != GST_PAD_LINK_OK) {
    g_printerr (TOOL ": cannot link the decoded video into the stabilizer\n");
    fail (pass);
  }
  gst_object_unref (sink);
}

/* A stream of IN that is not re-encoded: parsed, queued, into the muxer (or
 * a fakesink in pass 1, or when OUT's container cannot hold it). */
static void
add_copied_stream (Pass *pass, GstPad *pad, GstCaps *caps)
{
  GstElement *queue = make ("queue");
  GstPad *queue_src, *target = NULL;
  GstElement *sink = NULL;

  gst_bin_add (GST_BIN (pass->pipeline), queue);
  /* Unbounded: see the comment at the top of the file. */
  g_object_set (queue, "max-size-buffers", 0, "max-size-bytes", 0,
      "max-size-time", (guint64)0, NULL);
  queue_src = gst_element_get_static_pad (queue, "src");
  if (pass->mux)
    target = gst_element_get_compatible_pad (pass->mux, queue_src, caps);
  if (target == NULL) {
    if (pass->mux && !pass->opt->quiet) {
      gchar *s = gst_caps_to_string (caps);
      g_printerr (TOOL ": warning: %s cannot hold the stream %s: left out\n",
          GST_OBJECT_NAME (pass->mux), s);
      g_free (s);
    }
    sink = make ("fakesink");
    g_object_set (sink, "sync", FALSE, NULL);
    gst_bin_add (GST_BIN (pass->pipeline), sink);
    target = gst_element_get_static_pad (sink, "sink");
  }
  gst_pad_link (queue_src, target);
  gst_object_unref (target);
  gst_object_unref (queue_src);
  if (sink)
    gst_element_sync_state_with_parent (sink);
  gst_element_sync_state_with_parent (queue);
  {
    GstPad *queue_sink = gst_element_get_static_pad (queue, "sink");
    gst_pad_link (pad, queue_sink);
    gst_object_unref (queue_sink);
  }
}

static void
on_parsed_pad (GstElement *parsebin, GstPad *pad, gpointer user_data)
{
  Pass *pass = user_data;
  GstCaps *caps = gst_pad_get_current_caps (pad);
  const gchar *media;

  (void)parsebin;
  if (caps == NULL)
    caps = gst_pad_query_caps (pad, NULL);
  media = gst_structure_get_name (gst_caps_get_structure (caps, 0));
  if (g_str_has_prefix (media, "video/") && !pass->have_video) {
    GstElement *queue = make ("queue"), *decodebin = make ("decodebin");
    GstPad *queue_sink;

    pass->have_video = TRUE;
    pass->video_pad = gst_object_ref (pad);
    /* The muxer's video pad is requested now, before any stream sends
     * data: a muxer that has started refuses new pads. */
    if (pass->mux) {
      GstPad *mux_pad = gst_element_request_pad_simple (pass->mux, "video_%u");
      g_object_set_data_full (G_OBJECT (pass->mux), "video-pad", mux_pad,
          gst_object_unref);
    }
    gst_bin_add_many (GST_BIN (pass->pipeline), queue, decodebin, NULL);
    gst_element_link (queue, decodebin);
    g_signal_connect (decodebin, "pad-added", G_CALLBACK (on_decoded_pad),
        pass);
    gst_element_sync_state_with_parent (decodebin);
    gst_element_sync_state_with_parent (queue);
    queue_sink = gst_element_get_static_pad (queue, "sink");
    gst_pad_link (pad, queue_sink);
    gst_object_unref (queue_sink);
  } else {
    add_copied_stream (pass, pad, caps);
  }
  gst_caps_unref (caps);
}

static void
on_no_more_pads (GstElement *parsebin, gpointer user_data)
{
  Pass *pass = user_data;

  (void)parsebin;
  if (!pass->have_video) {
    g_printerr (TOOL ": %s has no video stream\n", pass->opt->input);
    fail (pass);
  }
}

static gboolean
on_bus_message (GstBus *bus, GstMessage *msg, gpointer user_data)
{
  Pass *pass = user_data;

  (void)bus;
  switch (GST_MESSAGE_TYPE (msg)) {
    case GST_MESSAGE_EOS:
      pass->finished = TRUE;
      g_main_loop_quit (pass->loop);
      break;
    case GST_MESSAGE_ERROR: {
      GError *err = NULL;
      gchar *debug = NULL;
      const gchar *src = GST_OBJECT_NAME (GST_MESSAGE_SRC (msg));

      if (pass->failed)
        break; /* the first error says why */
      gst_message_parse_error (msg, &err, &debug);
      if (pass->tty)
        g_printerr ("\n");
      if (g_str_has_prefix (src, "filesrc") ||
          g_str_has_prefix (src, "typefind") ||
          g_str_has_prefix (src, "parsebin"))
        g_printerr (TOOL ": cannot read %s: %s\n", pass->opt->input,
            err->message);
      else if (g_str_has_prefix (src, "filesink"))
        g_printerr (TOOL ": cannot write %s: %s\n", pass->opt->output,
            err->message);
      else
        g_printerr (TOOL ": %s: error from %s: %s\n", pass->label, src,
            err->message);
      g_printerr (TOOL ": debug: %s\n", debug ? debug : "(none)");
      g_clear_error (&err);
      g_free (debug);
      fail (pass);
      break;
    }
    case GST_MESSAGE_WARNING: {
      GError *err = NULL;
      gchar *debug = NULL;
      gst_message_parse_warning (msg, &err, &debug);
      if (!pass->opt->quiet)
        g_printerr ("%s" TOOL ": warning from %s: %s\n", pass->tty ? "\n" : "",
            GST_OBJECT_NAME (GST_MESSAGE_SRC (msg)), err->message);
      g_clear_error (&err);
      g_free (debug);
      break;
    }
    default:
      break;
  }
  return G_SOURCE_CONTINUE;
}

/* Runs one pass to the end; returns its frame count, or -1 on failure. */
static gint
run_pass (const Options *opt, PassKind kind, const gchar *transform,
    const gchar *label)
{
  Pass pass = { 0 };
  GstElement *src, *parsebin, *sink = NULL;
  GstBus *bus;
  guint tick = 0;
  gdouble seconds;

  pass.opt = opt;
  pass.kind = kind;
  pass.transform = transform;
  pass.label = label;
  pass.last_decile = -1;
  pass.tty = opt->progress >= 0 && isatty (STDERR_FILENO);
  pass.loop = g_main_loop_new (NULL, FALSE);
  pass.pipeline = gst_pipeline_new (NULL);
  src = make ("filesrc");
  parsebin = make ("parsebin");
  if (!src || !parsebin)
    return -1;
  g_object_set (src, "location", opt->input, NULL);
  gst_bin_add_many (GST_BIN (pass.pipeline), src, parsebin, NULL);
  gst_element_link (src, parsebin);
  if (kind != PASS_ANALYSE) {
    pass.mux = make (muxer_for (opt->output));
    sink = make ("filesink");
    if (!pass.mux || !sink)
      return -1;
    g_object_set (sink, "location", opt->output, NULL);
    gst_bin_add_many (GST_BIN (pass.pipeline), pass.mux, sink, NULL);
    gst_element_link (pass.mux, sink);
  }
  g_signal_connect (parsebin, "pad-added", G_CALLBACK (on_parsed_pad), &pass);
  g_signal_connect (parsebin, "no-more-pads", G_CALLBACK (on_no_more_pads),
      &pass);

  bus = gst_element_get_bus (pass.pipeline);
  gst_bus_add_watch (bus, on_bus_message, &pass);
  if (opt->progress > 0 || (opt->progress == 0 && pass.tty))
    tick = g_timeout_add (pass.tty ? 250 : 500, on_progress_tick, &pass);
  pass.start_us = g_get_monotonic_time ();
  if (gst_element_set_state (pass.pipeline, GST_STATE_PLAYING) ==
          GST_STATE_CHANGE_FAILURE &&
      !pass.failed) {
    /* The ERROR message on the bus says why: read it. */
  }
  g_main_loop_run (pass.loop);
  if (tick) {
    if (!pass.failed) {
      pass.last_decile = -1; /* the 100% line */
      on_progress_tick (&pass);
    }
    g_source_remove (tick);
    if (pass.tty)
      g_printerr ("\n");
  }
  seconds = (g_get_monotonic_time () - pass.start_us) / 1e6;
  gst_element_set_state (pass.pipeline, GST_STATE_NULL);
  gst_bus_remove_watch (bus);
  gst_object_unref (bus);
  if (pass.video_pad)
    gst_object_unref (pass.video_pad);
  gst_object_unref (pass.pipeline);
  g_main_loop_unref (pass.loop);
  if (pass.failed)
    return -1;
  if (!pass.have_video) {
    g_printerr (TOOL ": %s has no video stream\n", opt->input);
    return -1;
  }
  if (pass.frames == 0) {
    g_printerr (TOOL ": %s: no video frame came out of %s\n", label,
        opt->input);
    return -1;
  }
  if (!opt->quiet)
    g_printerr (TOOL ": %s: %d frames in %.1f s (%.1f fps)\n", label,
        pass.frames, seconds, seconds > 0 ? pass.frames / seconds : 0.0);
  return pass.frames;
}

static gboolean
check_files (const Options *opt)
{
  FILE *f;
  gchar *dir;
  gboolean ok = TRUE;

  if (g_file_test (opt->input, G_FILE_TEST_IS_DIR)) {
    g_printerr (TOOL ": cannot read %s: it is a directory\n", opt->input);
    return FALSE;
  }
  f = g_fopen (opt->input, "rb");
  if (f == NULL) {
    g_printerr (TOOL ": cannot read %s: %s\n", opt->input, g_strerror (errno));
    return FALSE;
  }
  fclose (f);
  if (muxer_for (opt->output) == NULL) {
    g_printerr (TOOL ": %s: unknown container; OUT must end in .mp4, .m4v, "
                     ".mov or .mkv\n",
        opt->output);
    return FALSE;
  }
  {
    gchar *a = g_canonicalize_filename (opt->input, NULL);
    gchar *b = g_canonicalize_filename (opt->output, NULL);
    ok = strcmp (a, b) != 0;
    g_free (a);
    g_free (b);
    if (!ok) {
      g_printerr (TOOL ": OUT is IN (%s): write elsewhere\n", opt->input);
      return FALSE;
    }
  }
  if (g_file_test (opt->output, G_FILE_TEST_IS_DIR)) {
    g_printerr (TOOL ": cannot write %s: it is a directory\n", opt->output);
    return FALSE;
  }
  dir = g_path_get_dirname (opt->output);
  if (g_file_test (opt->output, G_FILE_TEST_EXISTS)
          ? access (opt->output, W_OK) != 0
          : access (dir, W_OK) != 0) {
    g_printerr (TOOL ": cannot write %s: %s\n", opt->output,
        g_strerror (errno));
    ok = FALSE;
  }
  g_free (dir);
  return ok;
}

static gboolean
parse_number (const gchar *option, const gchar *text, gdouble lo, gdouble hi,
    gdouble *out)
{
  gchar *end = NULL;
  gdouble v = g_ascii_strtod (text, &end);
  if (end == text || *end != '\0' || v < lo || v > hi) {
    g_printerr (TOOL ": %s needs a number from %g to %g, not '%s'\n", option,
        lo, hi, text);
    return FALSE;
  }
  *out = v;
  return TRUE;
}

int
main (int argc, char **argv)
{
  Options opt = { 0 };
  gint positional = 0;
  GstElement *probe;
  gchar *tmpdir = NULL, *transform = NULL;
  gint status = 0;
  gint64 t0;

  opt.codec = "h264";
  opt.preset = "medium";
  opt.crop_percent = -1;
  opt.lookahead = -1;
  opt.quality = -1;
  gst_init (&argc, &argv);

  for (gint i = 1; i < argc; i++) {
    const gchar *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    gdouble n;
    if (!strcmp (a, "-h") || !strcmp (a, "--help")) {
      usage (stdout);
      return 0;
    } else if (!strcmp (a, "--live")) {
      opt.live = TRUE;
    } else if (!strcmp (a, "--preview")) {
      opt.preview = TRUE;
    } else if (!strcmp (a, "--progress")) {
      opt.progress = 1;
    } else if (!strcmp (a, "--no-progress")) {
      opt.progress = -1;
    } else if (!strcmp (a, "-q") || !strcmp (a, "--quiet")) {
      opt.quiet = TRUE;
      opt.progress = -1;
    } else if (v && !strcmp (a, "--method")) {
      opt.method = argv[++i];
    } else if (v && !strcmp (a, "--props")) {
      opt.props = argv[++i];
    } else if (v && !strcmp (a, "--transform-file")) {
      opt.transform_keep = argv[++i];
    } else if (v && !strcmp (a, "--speed-preset")) {
      opt.preset = argv[++i];
    } else if (v && !strcmp (a, "--codec")) {
      opt.codec = argv[++i];
      if (strcmp (opt.codec, "h264") && strcmp (opt.codec, "h265")) {
        g_printerr (TOOL ": --codec is h264 or h265, not '%s'\n", opt.codec);
        return 2;
      }
    } else if (v && !strcmp (a, "--crop")) {
      if (!parse_number (a, argv[++i], 0, 50, &opt.crop_percent))
        return 2;
    } else if (v && !strcmp (a, "--lookahead")) {
      if (!parse_number (a, argv[++i], 0, 10000, &n))
        return 2;
      opt.lookahead = (gint)n;
    } else if (v && !strcmp (a, "--quality")) {
      if (!parse_number (a, argv[++i], 0, 51, &n))
        return 2;
      opt.quality = (gint)n;
    } else if (a[0] == '-' && a[1] != '\0') {
      g_printerr (TOOL ": unknown or incomplete option '%s' (try --help)\n", a);
      return 2;
    } else if (positional == 0) {
      opt.input = a, positional++;
    } else if (positional == 1) {
      opt.output = a, positional++;
    } else {
      g_printerr (TOOL ": one IN and one OUT (try --help)\n");
      return 2;
    }
  }
  if (opt.input == NULL || opt.output == NULL) {
    usage (stderr);
    return 2;
  }

  probe = gst_element_factory_make ("disstab", NULL);
  if (probe == NULL) {
    g_printerr (TOOL ": the disstab element is not installed (for a build "
                     "tree: GST_PLUGIN_PATH=build/gst)\n");
    return 1;
  }
  gst_object_ref_sink (probe);
  if (opt.method) {
    GParamSpec *pspec =
        g_object_class_find_property (G_OBJECT_GET_CLASS (probe), "method");
    GValue value = G_VALUE_INIT;
    gboolean ok;
    g_value_init (&value, pspec->value_type);
    ok = gst_value_deserialize_with_pspec (&value, opt.method, pspec);
    g_value_unset (&value);
    if (!ok) {
      g_printerr (TOOL ": --method: no method '%s' (kmeans, block, phase, "
                       "harris, anisotropy)\n",
          opt.method);
      return 2;
    }
  }
  if (!parse_props (&opt, probe))
    return 2;
  gst_object_unref (probe);
  if (!check_files (&opt))
    return 1;

  t0 = g_get_monotonic_time ();
  if (opt.live) {
    status = run_pass (&opt, PASS_LIVE, NULL, "stabilize") < 0;
    if (status)
      g_unlink (opt.output); /* a half-written file plays nowhere */
  } else {
    GError *error = NULL;
    gint analysed, applied;

    if (opt.transform_keep) {
      transform = g_strdup (opt.transform_keep);
    } else {
      tmpdir = g_dir_make_tmp ("disstab-stabilize-XXXXXX", &error);
      if (tmpdir == NULL) {
        g_printerr (TOOL ": cannot make a temporary directory: %s\n",
            error->message);
        g_clear_error (&error);
        return 1;
      }
      transform = g_build_filename (tmpdir, "transform.csv", NULL);
    }
    analysed = run_pass (&opt, PASS_ANALYSE, transform, "pass 1/2 analyse");
    applied = analysed < 0 ? -1
                           : run_pass (&opt, PASS_APPLY, transform,
                                 "pass 2/2 stabilize");
    status = applied < 0;
    if (analysed >= 0 && applied < 0)
      g_unlink (opt.output);
    if (applied >= 0 && applied != analysed && !opt.quiet)
      g_printerr (TOOL ": warning: pass 1 saw %d frames, pass 2 %d\n", analysed,
          applied);
    if (tmpdir) {
      g_unlink (transform);
      g_rmdir (tmpdir);
    }
  }
  if (status == 0 && !opt.quiet)
    g_printerr (TOOL ": %s -> %s in %.1f s\n", opt.input, opt.output,
        (g_get_monotonic_time () - t0) / 1e6);
  g_free (transform);
  g_free (tmpdir);
  g_strfreev (opt.prop_names);
  g_strfreev (opt.prop_values);
  return status;
}
