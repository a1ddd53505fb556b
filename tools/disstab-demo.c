/* disstab-demo: stabilize a clip with the disstab element and write a
 * side-by-side comparison (input left, stabilized right) plus a CSV of the
 * element's per-frame bus messages.
 *
 *   disstab-demo [options] INPUT OUTPUT [MOTION.csv]
 *
 * OUTPUT ending in .avi is written as MJPEG (jpegenc ! avimux), anything
 * else as H.264 in MP4 (x264enc ! mp4mux). The pipeline:
 *
 *   filesrc ! decodebin ! videoconvert ! video/x-raw,format=I420 ! tee name=t
 *   t. ! queue (unbounded) ! [textoverlay] ! mix.sink_0
 *   t. ! queue ! disstab post-messages=true PROPS ! queue ! [textoverlay] ! mix.sink_1
 *   compositor name=mix ! videoconvert ! ENCODER ! MUXER ! filesink
 *
 * with mix.sink_1::xpos set to the input width as soon as the caps are known,
 * so the compositor's output is twice as wide as the input.
 */

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gst/gst.h>
#include <gst/video/video.h>

/* The fields of a "disstab" element message, in CSV column order. */
static const char *const motion_fields[] = {
  "timestamp",
  "dx",
  "dy",
  "dtheta",
  "confidence",
  "correction-x",
  "correction-y",
  "correction-theta",
  "path-x",
  "path-y",
  "path-theta",
  "smoothed-x",
  "smoothed-y",
  "smoothed-theta",
  "analysed",
};
#define N_MOTION_FIELDS (G_N_ELEMENTS (motion_fields))

typedef struct
{
  GstElement *mix;
  gint width;
} CapsProbeData;

static void
usage (FILE *to)
{
  fprintf (to,
      "usage: disstab-demo [options] INPUT OUTPUT [MOTION.csv]\n"
      "  --csv FILE        write the element's per-frame messages here\n"
      "                    (same as the third argument)\n"
      "  --props STRING    extra disstab properties, e.g. \"method=kmeans\"\n"
      "  --no-labels       do not draw \"input\"/\"stabilized\" on the halves\n"
      "  --quiet           print nothing but errors\n"
      "  --expect-frames N fail unless the element posted exactly N messages\n"
      "OUTPUT ending in .avi: MJPEG in AVI; otherwise H.264 in MP4.\n"
      "The disstab plugin must be found by GStreamer: for an uninstalled\n"
      "build, run with GST_PLUGIN_PATH=build/gst.\n");
}

/* Caps reach the tee's sink pad before the compositor's pads see them:
 * place the stabilized half right of the input here, so the compositor
 * negotiates an output twice as wide. */
static GstPadProbeReturn
on_tee_event (GstPad *pad, GstPadProbeInfo *info, gpointer user_data)
{
  CapsProbeData *data = user_data;
  GstEvent *event = GST_PAD_PROBE_INFO_EVENT (info);
  GstCaps *caps = NULL;
  GstVideoInfo vinfo;
  GstPad *right;

  (void)pad;
  if (GST_EVENT_TYPE (event) != GST_EVENT_CAPS)
    return GST_PAD_PROBE_OK;
  gst_event_parse_caps (event, &caps);
  if (!caps || !gst_video_info_from_caps (&vinfo, caps))
    return GST_PAD_PROBE_OK;
  if (vinfo.width == data->width)
    return GST_PAD_PROBE_OK;
  data->width = vinfo.width;
  right = gst_element_get_static_pad (data->mix, "sink_1");
  if (right) {
    g_object_set (right, "xpos", vinfo.width, NULL);
    gst_object_unref (right);
  }
  return GST_PAD_PROBE_OK;
}

static void
append_value (GString *out, const GValue *v)
{
  gchar buf[G_ASCII_DTOSTR_BUF_SIZE];

  if (G_VALUE_HOLDS_DOUBLE (v)) {
    g_string_append (out,
        g_ascii_formatd (buf, sizeof buf, "%.6f", g_value_get_double (v)));
  } else if (G_VALUE_HOLDS_FLOAT (v)) {
    g_string_append (out,
        g_ascii_formatd (buf, sizeof buf, "%.6f", g_value_get_float (v)));
  } else if (G_VALUE_HOLDS_BOOLEAN (v)) {
    g_string_append (out, g_value_get_boolean (v) ? "1" : "0");
  } else if (G_VALUE_HOLDS_INT (v)) {
    g_string_append_printf (out, "%d", g_value_get_int (v));
  } else if (G_VALUE_HOLDS_UINT (v)) {
    g_string_append_printf (out, "%u", g_value_get_uint (v));
  } else if (G_VALUE_HOLDS_INT64 (v)) {
    g_string_append_printf (out, "%" G_GINT64_FORMAT, g_value_get_int64 (v));
  } else if (G_VALUE_HOLDS_UINT64 (v)) {
    g_string_append_printf (out, "%" G_GUINT64_FORMAT, g_value_get_uint64 (v));
  } else if (G_VALUE_HOLDS_STRING (v)) {
    const gchar *s = g_value_get_string (v);
    g_string_append (out, s ? s : "");
  } else {
    gchar *s = gst_value_serialize (v);
    if (s) {
      /* Keep the row parseable: no separators inside a field. */
      g_strdelimit (s, ",\n\r", ' ');
      g_string_append (out, s);
      g_free (s);
    }
  }
}

static gboolean
is_disstab_message (GstMessage *msg)
{
  const GstStructure *s = gst_message_get_structure (msg);
  if (!s)
    return FALSE;
  return gst_structure_has_name (s, "disstab");
}

static gboolean
ends_with_ci (const gchar *s, const gchar *suffix)
{
  gsize ls = strlen (s), lx = strlen (suffix);
  return ls >= lx && g_ascii_strcasecmp (s + ls - lx, suffix) == 0;
}

int
main (int argc, char **argv)
{
  const gchar *input = NULL, *output = NULL, *csv_path = NULL;
  const gchar *props = "";
  gboolean labels = TRUE, quiet = FALSE;
  GError *error = NULL;
  GstElement *pipeline, *src, *sink, *tee, *mix;
  GstPad *tee_sink;
  GstBus *bus;
  FILE *csv = NULL;
  CapsProbeData probe = { NULL, 0 };
  gchar *description;
  const gchar *encode;
  gint64 t_start;
  guint64 rows = 0;
  guint64 analysed = 0;
  gdouble confidence_sum = 0.0;
  gboolean missing_reported = FALSE;
  int status = 0;
  int positional = 0;
  gint64 expect_frames = -1;
  int i;

  gst_init (&argc, &argv);

  for (i = 1; i < argc; i++) {
    const gchar *a = argv[i];
    if (!strcmp (a, "-h") || !strcmp (a, "--help")) {
      usage (stdout);
      return 0;
    } else if (!strcmp (a, "--csv") && i + 1 < argc) {
      csv_path = argv[++i];
    } else if (!strcmp (a, "--props") && i + 1 < argc) {
      props = argv[++i];
    } else if (!strcmp (a, "--expect-frames") && i + 1 < argc) {
      expect_frames = g_ascii_strtoll (argv[++i], NULL, 10);
    } else if (!strcmp (a, "--no-labels")) {
      labels = FALSE;
    } else if (!strcmp (a, "--quiet") || !strcmp (a, "-q")) {
      quiet = TRUE;
    } else if (a[0] == '-' && a[1] != '\0') {
      fprintf (stderr, "disstab-demo: unknown or incomplete option '%s'\n", a);
      usage (stderr);
      return 2;
    } else {
      switch (positional++) {
        case 0:
          input = a;
          break;
        case 1:
          output = a;
          break;
        case 2:
          csv_path = a;
          break;
        default:
          fprintf (stderr, "disstab-demo: too many arguments\n");
          usage (stderr);
          return 2;
      }
    }
  }
  if (!input || !output) {
    usage (stderr);
    return 2;
  }
  if (!g_file_test (input, G_FILE_TEST_IS_REGULAR)) {
    fprintf (stderr, "disstab-demo: no such file: %s\n", input);
    return 1;
  }

  if (ends_with_ci (output, ".avi")) {
    encode = "jpegenc quality=90 ! avimux";
  } else {
    GstElementFactory *x264 = gst_element_factory_find ("x264enc");
    if (!x264) {
      fprintf (stderr,
          "disstab-demo: x264enc not found (Debian: "
          "gstreamer1.0-plugins-ugly); write an .avi output instead\n");
      return 1;
    }
    gst_object_unref (x264);
    encode =
        "x264enc speed-preset=veryfast pass=qual quantizer=21 "
        "key-int-max=60 ! video/x-h264,profile=high ! mp4mux faststart=true";
  }
  if (labels) {
    GstElementFactory *overlay = gst_element_factory_find ("textoverlay");
    if (overlay) {
      gst_object_unref (overlay);
    } else {
      fprintf (stderr, "disstab-demo: warning: textoverlay not found "
                       "(Debian: gstreamer1.0-x), the halves get no labels\n");
      labels = FALSE;
    }
  }

  description = g_strdup_printf (
      "filesrc name=src ! decodebin ! videoconvert ! video/x-raw,format=I420 "
      "! tee name=t "
      /* The input half waits for disstab's look-ahead: unbounded in bytes
       * and time, or a large frame times the held frames overflows the
       * queue's 10 MB default and the compositor never gets its pair. Both
       * halves drain at one rate, so it holds at most the look-ahead. */
      "t. ! queue max-size-bytes=0 max-size-time=0 max-size-buffers=0 ! %s "
      "mix.sink_0 "
      "t. ! queue ! disstab name=stab post-messages=true %s ! queue ! %s "
      "mix.sink_1 "
      "compositor name=mix background=black ! videoconvert ! %s "
      "! filesink name=sink",
      labels ? "textoverlay text=input valignment=top halignment=left "
               "shaded-background=true font-desc=\"Sans 12\" !"
             : "",
      props,
      labels ? "textoverlay text=stabilized valignment=top halignment=left "
               "shaded-background=true font-desc=\"Sans 12\" !"
             : "",
      encode);

  pipeline = gst_parse_launch_full (description, NULL,
      GST_PARSE_FLAG_FATAL_ERRORS, &error);
  if (!pipeline) {
    fprintf (stderr, "disstab-demo: cannot build the pipeline: %s\n",
        error ? error->message : "unknown error");
    GstElementFactory *stab = gst_element_factory_find ("disstab");
    if (stab)
      gst_object_unref (stab);
    else
      fprintf (stderr,
          "disstab-demo: the disstab element was not found; "
          "for an uninstalled build set GST_PLUGIN_PATH=build/gst\n");
    fprintf (stderr, "disstab-demo: pipeline was: %s\n", description);
    g_clear_error (&error);
    g_free (description);
    return 1;
  }
  g_free (description);

  src = gst_bin_get_by_name (GST_BIN (pipeline), "src");
  sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  tee = gst_bin_get_by_name (GST_BIN (pipeline), "t");
  mix = gst_bin_get_by_name (GST_BIN (pipeline), "mix");
  g_object_set (src, "location", input, NULL);
  g_object_set (sink, "location", output, NULL);
  probe.mix = mix;
  tee_sink = gst_element_get_static_pad (tee, "sink");
  gst_pad_add_probe (tee_sink, GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM,
      on_tee_event, &probe, NULL);
  gst_object_unref (tee_sink);

  if (csv_path) {
    csv = fopen (csv_path, "w");
    if (!csv) {
      fprintf (stderr, "disstab-demo: cannot write %s: %s\n", csv_path,
          g_strerror (errno));
      status = 1;
      goto out;
    }
    fputs ("frame", csv);
    for (i = 0; i < (int)N_MOTION_FIELDS; i++)
      fprintf (csv, ",%s", motion_fields[i]);
    fputc ('\n', csv);
  }

  t_start = g_get_monotonic_time ();
  if (gst_element_set_state (pipeline, GST_STATE_PLAYING) ==
      GST_STATE_CHANGE_FAILURE) {
    /* The error message on the bus says why; fall through to read it. */
  }

  bus = gst_element_get_bus (pipeline);
  for (;;) {
    GstMessage *msg = gst_bus_timed_pop_filtered (bus, GST_CLOCK_TIME_NONE,
        GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_WARNING |
            GST_MESSAGE_ELEMENT);
    gboolean done = FALSE;

    switch (GST_MESSAGE_TYPE (msg)) {
      case GST_MESSAGE_EOS:
        done = TRUE;
        break;
      case GST_MESSAGE_ERROR: {
        GError *err = NULL;
        gchar *dbg = NULL;
        gst_message_parse_error (msg, &err, &dbg);
        fprintf (stderr, "disstab-demo: error from %s: %s\n",
            GST_OBJECT_NAME (GST_MESSAGE_SRC (msg)), err->message);
        if (dbg)
          fprintf (stderr, "disstab-demo: debug: %s\n", dbg);
        g_clear_error (&err);
        g_free (dbg);
        status = 1;
        done = TRUE;
        break;
      }
      case GST_MESSAGE_WARNING: {
        GError *err = NULL;
        gchar *dbg = NULL;
        gst_message_parse_warning (msg, &err, &dbg);
        fprintf (stderr, "disstab-demo: warning from %s: %s\n",
            GST_OBJECT_NAME (GST_MESSAGE_SRC (msg)), err->message);
        g_clear_error (&err);
        g_free (dbg);
        break;
      }
      case GST_MESSAGE_ELEMENT: {
        const GstStructure *s;
        gdouble conf;
        gboolean an;
        if (!is_disstab_message (msg))
          break;
        s = gst_message_get_structure (msg);
        if (gst_structure_get_double (s, "confidence", &conf))
          confidence_sum += conf;
        if (gst_structure_get_boolean (s, "analysed", &an) && an)
          analysed++;
        if (csv) {
          GString *row = g_string_new (NULL);
          g_string_append_printf (row, "%" G_GUINT64_FORMAT, rows);
          for (i = 0; i < (int)N_MOTION_FIELDS; i++) {
            const GValue *v = gst_structure_get_value (s, motion_fields[i]);
            g_string_append_c (row, ',');
            if (v) {
              append_value (row, v);
            } else if (!missing_reported) {
              gchar *str = gst_structure_to_string (s);
              fprintf (stderr,
                  "disstab-demo: warning: message has no field "
                  "'%s' (column left empty): %s\n",
                  motion_fields[i], str);
              g_free (str);
              missing_reported = TRUE;
            }
          }
          g_string_append_c (row, '\n');
          fputs (row->str, csv);
          g_string_free (row, TRUE);
        }
        rows++;
        break;
      }
      default:
        break;
    }
    gst_message_unref (msg);
    if (done)
      break;
  }
  gst_object_unref (bus);

  if (status == 0 && !quiet) {
    gdouble secs = (g_get_monotonic_time () - t_start) / 1e6;
    printf ("disstab-demo: %" G_GUINT64_FORMAT " frames in %.1f s "
            "(%.1f frames/s), %" G_GUINT64_FORMAT
            " analysed, mean confidence %.3f"
            " -> %s%s%s\n",
        rows, secs, secs > 0 ? rows / secs : 0.0, analysed,
        rows ? confidence_sum / rows : 0.0, output, csv_path ? ", " : "",
        csv_path ? csv_path : "");
  }
  if (status == 0 && rows == 0) {
    fprintf (stderr, "disstab-demo: the element posted no messages "
                     "(is post-messages supported?)\n");
    status = 1;
  }
  if (status == 0 && expect_frames >= 0 && rows != (guint64)expect_frames) {
    fprintf (stderr,
        "disstab-demo: expected %" G_GINT64_FORMAT " messages, "
        "got %" G_GUINT64_FORMAT "\n",
        expect_frames, rows);
    status = 1;
  }

out:
  gst_element_set_state (pipeline, GST_STATE_NULL);
  if (csv && fclose (csv) != 0) {
    fprintf (stderr, "disstab-demo: error writing %s\n", csv_path);
    status = 1;
  }
  gst_object_unref (src);
  gst_object_unref (sink);
  gst_object_unref (tee);
  gst_object_unref (mix);
  gst_object_unref (pipeline);
  return status;
}
