#!/usr/bin/python3
"""disstab-rtsp in Python (PyGObject): stabilize a source, serve it over RTSP
and print each frame's motion and confidence from the bus messages.

    examples/disstab_rtsp.py                        # videotestsrc, rtsp://127.0.0.1:8554/stab
    examples/disstab_rtsp.py --file shaky.mp4       # or --source "any gst-launch source"
    examples/disstab_rtsp.py --port 0 --frames 30   # any free port, quit after 30 frames

It runs with the system Python (/usr/bin/python3), which is the one Debian's
python3-gi and gir1.2-gst-rtsp-server-1.0 are installed for. Errors are
reported here, on the server side, with exit status 1: a launch line that
does not parse (a bad --props value) before serving, and any ERROR the
media's pipeline posts (a missing file), with its element and debug string.
"""
import argparse
import sys

import gi

gi.require_version("Gst", "1.0")
gi.require_version("GstRtspServer", "1.0")
from gi.repository import GLib, Gst, GstRtspServer

ap = argparse.ArgumentParser()
ap.add_argument("--source", default="videotestsrc is-live=true horizontal-speed=2 ! video/x-raw,width=320,height=240")
ap.add_argument("--file", help="stabilize this video file (filesrc ! decodebin) instead of --source")
ap.add_argument("--props", default="", help="disstab properties, e.g. border=adaptive-zoom")
ap.add_argument("--port", default="8554")
ap.add_argument("--frames", type=int, default=0, help="quit after this many frames (0: never)")
args = ap.parse_args()

Gst.init(None)
loop, frames, medias, failed = GLib.MainLoop(), [0], [], [False]
source = args.source
if args.file:
    location = args.file.replace("\\", "\\\\").replace('"', '\\"')
    source = f'filesrc location="{location}" ! decodebin'
launch = (f"( {source} ! videoconvert ! disstab post-messages=true {args.props} ! videoconvert"
          " ! x264enc tune=zerolatency speed-preset=ultrafast ! rtph264pay name=pay0 pt=96 )")

# The factory parses the launch line only when a client asks for the stream,
# and tells nobody what was wrong with it: parse it once now.
try:
    Gst.parse_launch_full(launch, None, Gst.ParseFlags.FATAL_ERRORS)
except GLib.Error as e:
    print(f"disstab_rtsp.py: invalid pipeline: {e.message}\ndisstab_rtsp.py: pipeline was: {launch}",
          file=sys.stderr, flush=True)
    sys.exit(1)


def on_message(bus, msg):
    s = msg.get_structure()
    if s is None or s.get_name() != "disstab" or frames[0] == args.frames > 0:
        return
    frames[0] += 1
    dx, dy, dtheta, confidence = (s.get_value(f) for f in ("dx", "dy", "dtheta", "confidence"))
    print(f"frame {frames[0]} motion dx={dx:+.2f} dy={dy:+.2f} dtheta={dtheta:+.3f} "
          f"confidence={confidence:.2f}", flush=True)
    if frames[0] == args.frames:
        loop.quit()  # thread-safe


def on_error(bus, msg):
    # gst-rtsp-server's own bus watch only logs it and answers the client
    # with a generic error: say here what failed, where and why.
    if failed[0]:
        return  # the first error says why; the rest follow from it
    err, debug = msg.parse_error()
    print(f"disstab_rtsp.py: ERROR from element {msg.src.get_name()}: {err.message}\n"
          f"disstab_rtsp.py: debug: {debug}", file=sys.stderr, flush=True)
    failed[0] = True
    loop.quit()


def on_media_configure(factory, media):
    medias.append(media)
    bus = media.get_element().get_parent().get_bus()  # the media's pipeline
    bus.enable_sync_message_emission()  # its bus watch belongs to the server
    bus.connect("sync-message::element", on_message)
    bus.connect("sync-message::error", on_error)


factory = GstRtspServer.RTSPMediaFactory()
factory.set_launch(launch)
factory.set_shared(True)
factory.connect("media-configure", on_media_configure)
server = GstRtspServer.RTSPServer(service=args.port)
server.get_mount_points().add_factory("/stab", factory)
server.attach(None)
print(f"serving rtsp://127.0.0.1:{server.get_bound_port()}/stab", flush=True)
loop.run()
for media in medias:  # stop the pipeline's threads before exiting
    media.unprepare()
print(f"{frames[0]} frames stabilized", flush=True)
sys.exit(1 if failed[0] else 0)
