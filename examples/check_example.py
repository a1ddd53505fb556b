#!/usr/bin/env python3
"""Runs an RTSP example (examples/disstab-rtsp.c or disstab_rtsp.py) as a
user would: starts it, plays its stream with an RTSP client (rtspsrc, H.264
decoded), and checks that it printed one motion/confidence line per frame
up to --frames and then quit by itself, and that the client decoded video.

    check_example.py --frames N -- COMMAND...      (COMMAND gets --port 0 --frames N)
    check_example.py --expect-error REGEX [--expect-error REGEX...] -- COMMAND...
    check_example.py --skip "reason"               exit 77: meson counts it as skipped

With --expect-error the example must fail on the server side: exit with a
non-zero status by itself (before serving, or once the client asked for the
stream) and print lines matching every REGEX.

Exit 77 as well when a GStreamer element the pipeline needs is missing."""
import argparse
import re
import shutil
import subprocess
import sys
import threading
import time

SKIP = 77

ap = argparse.ArgumentParser()
ap.add_argument("--frames", type=int, default=20)
ap.add_argument("--timeout", type=float, default=90)
ap.add_argument("--skip", help="skip with this reason")
ap.add_argument("--expect-error", action="append", default=[], metavar="REGEX",
                help="the example must exit non-zero and print this (repeatable)")
ap.add_argument("command", nargs="*")
args = ap.parse_args()

if args.skip:
    print(f"SKIP: {args.skip}")
    sys.exit(SKIP)

launch = shutil.which("gst-launch-1.0")
inspect = shutil.which("gst-inspect-1.0")
if not launch or not inspect:
    print("SKIP: gst-launch-1.0 / gst-inspect-1.0 not found")
    sys.exit(SKIP)
for element in ["disstab", "x264enc", "rtph264pay", "rtspsrc", "rtph264depay", "avdec_h264", "videoconvert"]:
    if subprocess.run([inspect, "--exists", "--atleast-version=0.0.0", element]).returncode != 0:
        print(f"SKIP: GStreamer element {element} not found")
        sys.exit(SKIP if element != "disstab" else 1)

server = subprocess.Popen(args.command + ["--port", "0", "--frames", str(args.frames)],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
lines, url = [], None
deadline = time.monotonic() + args.timeout


def read_lines():
    for line in server.stdout:
        lines.append(line.rstrip("\n"))


reader = threading.Thread(target=read_lines, daemon=True)
reader.start()
while url is None and time.monotonic() < deadline and server.poll() is None:
    for line in list(lines):
        m = re.match(r"serving (rtsp://\S+)", line)
        if m:
            url = m.group(1)
    time.sleep(0.05)
if url is None and args.expect_error and server.poll() is not None:
    reader.join(5)
    status = server.returncode
elif url is None:
    server.kill()
    reader.join(5)
    print("\n".join(lines))
    print("FAIL: the example never said where it serves")
    sys.exit(1)

# The client: TCP interleaved (no UDP ports to open), decoded to raw video.
client = None
if url is not None:
    client = subprocess.Popen([launch, "-v", "rtspsrc", f"location={url}", "protocols=tcp", "latency=0", "!",
                               "rtph264depay", "!", "h264parse", "!", "avdec_h264", "!", "fakesink", "silent=false"],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
client_out = []
if client is not None:
    client_reader = threading.Thread(target=lambda: client_out.extend(client.stdout), daemon=True)
    client_reader.start()
    try:
        status = server.wait(timeout=max(1.0, deadline - time.monotonic()))
    except subprocess.TimeoutExpired:
        server.kill()
        status = None
    reader.join(5)
    client.terminate()
    try:
        client.wait(timeout=10)
    except subprocess.TimeoutExpired:
        client.kill()
    client_reader.join(5)

print("\n".join(lines))
if args.expect_error:
    missing = [r for r in args.expect_error if not any(re.search(r, l) for l in lines)]
    print(f"example exit status {status}")
    if status is None:
        print("FAIL: the example did not quit by itself after the error")
        sys.exit(1)
    if status == 0:
        print("FAIL: the example exited with 0 after an error")
        sys.exit(1)
    if missing:
        print(f"FAIL: the example printed nothing matching {missing}")
        sys.exit(1)
    print("PASS")
    sys.exit(0)
frames = [l for l in lines if re.match(r"frame \d+ .*dx=[-+]\d+\.\d+ dy=[-+]\d+\.\d+ .*confidence=\d\.\d\d", l)]
decoded = sum("chain" in l for l in client_out)
print(f"{len(frames)} frame lines, client decoded {decoded} buffers, example exit status {status}")
if status != 0:
    print("FAIL: the example did not quit by itself after --frames" if status is None else
          f"FAIL: the example exited with {status}")
    print("".join(client_out[-20:]))
    sys.exit(1)
if len(frames) != args.frames:
    print(f"FAIL: expected {args.frames} frame lines")
    sys.exit(1)
if decoded < 1:
    print("FAIL: the RTSP client decoded nothing")
    print("".join(client_out[-20:]))
    sys.exit(1)
print("PASS")
