/* disstab-rtsp: stabilize a camera stream (RTP/H.264 over UDP) or a video
 * file, re-encode it and serve it over RTSP, printing each frame's motion
 * and confidence from the element's bus messages.
 *
 *   disstab-rtsp --udp 5000                      # camera sending RTP/H.264 to port 5000
 *   disstab-rtsp --file shaky.mp4 --props "border=adaptive-zoom"
 *   gst-play-1.0 rtsp://127.0.0.1:8554/stab      # or VLC, ffplay, rtspsrc
 *
 * Options: --port N (8554; 0: any free port), --mount PATH (/stab),
 * --props "disstab properties", --frames N (quit after N stabilized frames).
 *
 * Errors are reported here, on the server side, and end it with exit status
 * 1: a launch line that does not parse (a bad --props value) before serving,
 * and any ERROR the media's pipeline posts (a missing file, caps that do not
 * negotiate) with the element that posted it and its debug string. An RTSP
 * client only ever sees a generic failure.
 *
 * The media is shared: every client sees the same stabilized stream, and
 * the pipeline runs while at least one client plays it. Build:
 *   cc disstab-rtsp.c $(pkg-config --cflags --libs gstreamer-rtsp-server-1.0) */

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gst/gst.h>
#include <gst/rtsp-server/rtsp-server.h>

typedef struct
{
  GMainLoop *loop;
  gint frames;         /* atomic: messages arrive on the streaming thread */
  gint limit;          /* 0: run until interrupted */
  gint failed;         /* atomic: set when the pipeline posted an ERROR */
  GstRTSPMedia *media; /* the shared media, once a client asked for it */
} App;

/* One `disstab` element message per stabilized frame (docs/element.md,
 * Messages). Sync messages are emitted in the thread that posts them: the
 * media's own bus watch is left alone. */
static void
on_element_message (GstBus *bus, GstMessage *msg, gpointer user_data)
{
  App *app = user_data;
  const GstStructure *s = gst_message_get_structure (msg);
  guint64 pts = GST_CLOCK_TIME_NONE;
  gdouble dx = 0, dy = 0, dtheta = 0, confidence = 0, cx = 0, cy = 0, zoom = 1;
  gint n;

  (void)bus;
  if (s == NULL || !gst_structure_has_name (s, "disstab"))
    return;
  gst_structure_get_uint64 (s, "timestamp", &pts);
  gst_structure_get_double (s, "dx", &dx);
  gst_structure_get_double (s, "dy", &dy);
  gst_structure_get_double (s, "dtheta", &dtheta);
  gst_structure_get_double (s, "confidence", &confidence);
  gst_structure_get_double (s, "correction-x", &cx);
  gst_structure_get_double (s, "correction-y", &cy);
  gst_structure_get_double (s, "zoom", &zoom);

  n = g_atomic_int_add (&app->frames, 1) + 1;
  if (app->limit > 0 && n > app->limit)
    return; /* quitting: the pipeline stops in main() */
  g_print ("frame %d pts %" GST_TIME_FORMAT " motion dx=%+.2f dy=%+.2f "
           "dtheta=%+.3f confidence=%.2f correction %+.2f %+.2f zoom %.3f\n",
      n, GST_TIME_ARGS (pts), dx, dy, dtheta, confidence, cx, cy, zoom);
  if (app->limit > 0 && n == app->limit)
    g_main_loop_quit (app->loop); /* thread-safe */
}

/* An ERROR from the media's pipeline: print what failed, where and why, then
 * quit with a non-zero status. gst-rtsp-server's own bus watch only logs it
 * at debug level and answers the client with a generic error. */
static void
on_error_message (GstBus *bus, GstMessage *msg, gpointer user_data)
{
  App *app = user_data;
  GError *err = NULL;
  gchar *debug = NULL;

  (void)bus;
  if (!g_atomic_int_compare_and_exchange (&app->failed, 0, 1))
    return; /* the first error says why; the rest follow from it */
  gst_message_parse_error (msg, &err, &debug);
  g_printerr ("disstab-rtsp: ERROR from element %s: %s\n",
      GST_OBJECT_NAME (GST_MESSAGE_SRC (msg)), err->message);
  g_printerr ("disstab-rtsp: debug: %s\n", debug ? debug : "(none)");
  g_clear_error (&err);
  g_free (debug);
  g_main_loop_quit (app->loop); /* thread-safe */
}

/* Each new media pipeline: listen to its bus. */
static void
on_media_configure (GstRTSPMediaFactory *factory, GstRTSPMedia *media,
    gpointer user_data)
{
  GstElement *bin = gst_rtsp_media_get_element (media);
  GstObject *pipeline = gst_object_get_parent (GST_OBJECT (bin));
  GstBus *bus = gst_element_get_bus (
      GST_ELEMENT (pipeline ? pipeline : GST_OBJECT (bin)));

  (void)factory;
  if (((App *)user_data)->media == NULL)
    ((App *)user_data)->media = g_object_ref (media);
  gst_bus_enable_sync_message_emission (bus);
  g_signal_connect (bus, "sync-message::element",
      G_CALLBACK (on_element_message), user_data);
  g_signal_connect (bus, "sync-message::error", G_CALLBACK (on_error_message),
      user_data);
  gst_object_unref (bus);
  if (pipeline)
    gst_object_unref (pipeline);
  gst_object_unref (bin);
}

static GstRTSPFilterResult
close_client (GstRTSPServer *server, GstRTSPClient *client, gpointer data)
{
  (void)server;
  (void)client;
  (void)data;
  return GST_RTSP_FILTER_REMOVE;
}

static void
usage (const char *argv0)
{
  g_printerr ("usage: %s (--udp PORT | --file PATH) [--port N] [--mount PATH]"
              " [--props \"disstab properties\"] [--frames N]\n",
      argv0);
}

int
main (int argc, char **argv)
{
  const char *file = NULL, *mount = "/stab", *props = "", *port = "8554";
  int udp_port = 0;
  App app = { NULL, 0, 0, 0, NULL };
  GstRTSPServer *server;
  GstRTSPMountPoints *mounts;
  GstRTSPMediaFactory *factory;
  gchar *source, *launch;
  GstElement *check;
  GError *error = NULL;

  setvbuf (stdout, NULL, _IOLBF, 0); /* one line per frame, also into a pipe */
  gst_init (&argc, &argv);
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (v && strcmp (a, "--udp") == 0)
      udp_port = atoi (v), i++;
    else if (v && strcmp (a, "--file") == 0)
      file = v, i++;
    else if (v && strcmp (a, "--port") == 0)
      port = v, i++;
    else if (v && strcmp (a, "--mount") == 0)
      mount = v, i++;
    else if (v && strcmp (a, "--props") == 0)
      props = v, i++;
    else if (v && strcmp (a, "--frames") == 0)
      app.limit = atoi (v), i++;
    else {
      usage (argv[0]);
      return 2;
    }
  }
  if ((file == NULL) == (udp_port <= 0)) {
    usage (argv[0]);
    return 2;
  }

  if (file) {
    gchar *quoted = g_strescape (file, NULL);
    source = g_strdup_printf ("filesrc location=\"%s\" ! decodebin", quoted);
    g_free (quoted);
  } else {
    source =
        g_strdup_printf ("udpsrc port=%d caps=\"application/x-rtp,"
                         "media=video,encoding-name=H264,clock-rate=90000\" ! "
                         "rtpjitterbuffer "
                         "latency=50 ! rtph264depay ! h264parse ! avdec_h264",
            udp_port);
  }
  /* disstab holds no frame back by default (smoother=kalman lookahead=0);
   * x264enc tune=zerolatency does not either. */
  launch = g_strdup_printf (
      "( %s ! videoconvert ! disstab name=stab "
      "post-messages=true %s ! videoconvert ! x264enc tune=zerolatency "
      "speed-preset=ultrafast key-int-max=30 ! rtph264pay name=pay0 pt=96 "
      "config-interval=1 )",
      source, props);
  g_free (source);

  /* The factory parses the launch line only when a client asks for the
   * stream, and then tells nobody what was wrong with it: parse it once now
   * (a missing element, a property or value disstab does not have). */
  check =
      gst_parse_launch_full (launch, NULL, GST_PARSE_FLAG_FATAL_ERRORS, &error);
  if (check == NULL) {
    g_printerr ("disstab-rtsp: invalid pipeline: %s\n",
        error ? error->message : "unknown error");
    g_printerr ("disstab-rtsp: pipeline was: %s\n", launch);
    g_clear_error (&error);
    g_free (launch);
    return 1;
  }
  gst_object_unref (check);

  app.loop = g_main_loop_new (NULL, FALSE);
  server = gst_rtsp_server_new ();
  gst_rtsp_server_set_service (server, port);
  factory = gst_rtsp_media_factory_new ();
  gst_rtsp_media_factory_set_launch (factory, launch);
  gst_rtsp_media_factory_set_shared (factory, TRUE);
  g_signal_connect (factory, "media-configure", G_CALLBACK (on_media_configure),
      &app);
  mounts = gst_rtsp_server_get_mount_points (server);
  gst_rtsp_mount_points_add_factory (mounts, mount, factory);
  g_object_unref (mounts);

  if (gst_rtsp_server_attach (server, NULL) == 0) {
    g_printerr ("cannot listen on port %s\n", port);
    return 1;
  }
  g_print ("pipeline: %s\n", launch);
  g_print ("serving rtsp://127.0.0.1:%d%s\n",
      gst_rtsp_server_get_bound_port (server), mount);
  g_free (launch);

  g_main_loop_run (app.loop);

  /* Close the clients and stop the media's pipeline before going away:
   * its streaming threads still run. */
  gst_rtsp_server_client_filter (server, close_client, NULL);
  if (app.media) {
    gst_rtsp_media_unprepare (app.media);
    g_object_unref (app.media);
  }
  g_print ("%d frames stabilized\n", MIN (g_atomic_int_get (&app.frames),
                                         app.limit > 0 ? app.limit : G_MAXINT));
  g_object_unref (server);
  g_main_loop_unref (app.loop);
  return g_atomic_int_get (&app.failed) ? 1 : 0;
}
