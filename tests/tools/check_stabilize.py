#!/usr/bin/python3
"""Checks disstab-stabilize (tools/disstab-stabilize.c) end to end on
generated clips with an audio track:

- two passes, MP4 (H.264 + AAC) in and out, with --progress: every video
  frame kept, the audio packets bit-exact (ffmpeg's framemd5 of the copied
  packets: the same count, sizes and MD5s), progress lines with an ETA;
- --live --lookahead 30, Matroska (H.264 + Opus) in and out: the same, and
  no stall (the audio queue must hold what x264's and disstab's look-ahead
  keep back);
- --crop 8 --method block: the same;
- interlaced H.264: deinterlaced, one frame out per frame in;
- --preview: twice as wide, the audio still bit-exact;
- failures: a missing file, a text file, an audio-only file, an unwritable
  OUT, an unknown container, a bad --props value: non-zero exit and a
  message that names the file or the property.

    check_stabilize.py DISSTAB_STABILIZE SAMPLE.avi WORKDIR

The audio is compared with ffmpeg (an independent demuxer); the clips are
made with gst-launch-1.0 from SAMPLE.avi (disstab-make-sample) and
audiotestsrc."""
import os
import re
import shutil
import subprocess
import sys

SKIP = 77
tool, sample, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
failures = []

for program in ["gst-launch-1.0", "gst-inspect-1.0", "ffprobe", "ffmpeg"]:
    if shutil.which(program) is None:
        print(f"SKIP: {program} not found")
        sys.exit(SKIP)
for element in ["x264enc", "avenc_aac", "opusenc", "mp4mux", "matroskamux", "h264parse", "aacparse"]:
    if subprocess.run(["gst-inspect-1.0", "--exists", element]).returncode != 0:
        print(f"SKIP: GStreamer element {element} not found")
        sys.exit(SKIP)


def check(condition, what):
    print(("ok    " if condition else "FAIL  ") + what)
    if not condition:
        failures.append(what)


def make_clip(path, audio_encoder, muxer):
    # 45 frames at 30 fps, 1.5 s: 71 AAC frames (1024 samples at 48 kHz).
    pipeline = (f"filesrc location={sample} ! decodebin ! videoconvert ! "
                f"x264enc speed-preset=ultrafast key-int-max=15 ! h264parse ! {muxer} name=m ! "
                f"filesink location={path} "
                f"audiotestsrc wave=ticks num-buffers=70 samplesperbuffer=1024 ! "
                f"audio/x-raw,rate=48000,channels=2 ! {audio_encoder} ! m.")
    subprocess.run(["gst-launch-1.0", "-q"] + pipeline.split(), check=True, timeout=60)


def video_frames(path):
    out = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                          "-show_entries", "stream=nb_read_frames,width", "-of", "csv=p=0", path],
                         capture_output=True, text=True, timeout=60).stdout.strip()
    width, frames = out.split(",")
    return int(width), int(frames)


def audio_packets(path):
    """(size, md5) of every audio packet, copied out without decoding."""
    out = subprocess.run(["ffmpeg", "-v", "error", "-i", path, "-map", "0:a:0", "-c", "copy",
                          "-f", "framemd5", "-"], capture_output=True, text=True, timeout=60).stdout
    rows = [line.split(",") for line in out.splitlines() if line and not line.startswith("#")]
    return [(r[4].strip(), r[5].strip()) for r in rows]


def run(*args, timeout=180):
    try:
        p = subprocess.run([tool] + list(args), capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, "timed out (stalled?)"
    return p.returncode, p.stderr


def stabilize_and_compare(name, src, out, *args):
    status, err = run(*args, src, out)
    print(err)
    check(status == 0, f"{name}: exit status 0 (got {status})")
    if status != 0:
        return err
    width_in, frames_in = video_frames(src)
    width_out, frames_out = video_frames(out)
    expected_width = 2 * width_in if "--preview" in args else width_in
    check(width_out == expected_width, f"{name}: width {width_out} == {expected_width}")
    if "--preview" not in args:  # the compositor may repeat the last frame
        check(frames_out == frames_in, f"{name}: {frames_out} video frames out == {frames_in} in")
    a_in, a_out = audio_packets(src), audio_packets(out)
    check(len(a_in) > 0, f"{name}: the input has audio packets ({len(a_in)})")
    check(a_in == a_out, f"{name}: audio bit-exact ({len(a_out)} packets out, {len(a_in)} in, "
          f"{sum(x != y for x, y in zip(a_in, a_out))} differ)")
    return err


mp4 = os.path.join(work, "av.mp4")
mkv = os.path.join(work, "av.mkv")
make_clip(mp4, "avenc_aac ! aacparse", "mp4mux")
make_clip(mkv, "opusenc", "matroskamux")

err = stabilize_and_compare("two-pass mp4", mp4, os.path.join(work, "out.mp4"), "--progress")
for n in (1, 2):
    check(re.search(rf"pass {n}/2 \w+: \d+% \(.* of .*\), \d+ frames, .* fps, ETA \d+:\d\d", err) is not None,
          f"two-pass mp4: pass {n} progress lines with an ETA")
check("pass 2/2 stabilize: 100%" in err, "two-pass mp4: progress reaches 100%")

err = stabilize_and_compare("live mkv lookahead 30", mkv, os.path.join(work, "out.mkv"),
                            "--live", "--lookahead", "30", "--no-progress")
check("%" not in err, "--no-progress prints no progress")

stabilize_and_compare("crop 8 block", mp4, os.path.join(work, "crop.mp4"), "--crop", "8", "--method", "block", "-q")
status, err = run("--crop", "60", mp4, os.path.join(work, "x.mp4"), timeout=60)
check(status == 2 and "--crop needs a number from 0 to 50" in err, f"--crop 60: exit status 2 and says why ({err.strip()!r})")

# Interlaced H.264 (8-bit 4:2:0, what broadcast and DV cameras give):
# deinterlaced, one progressive frame per frame.
interlaced = os.path.join(work, "interlaced.mkv")
subprocess.run(["gst-launch-1.0", "-q", "videotestsrc", "num-buffers=30", "pattern=ball", "!",
                "video/x-raw,format=I420,width=320,height=240,framerate=30/1,interlace-mode=interleaved,"
                "field-order=top-field-first", "!", "x264enc", "interlaced=true", "speed-preset=ultrafast", "!",
                "h264parse", "!", "matroskamux", "!", "filesink", f"location={interlaced}"], check=True, timeout=60)
status, err = run("-q", interlaced, os.path.join(work, "deinterlaced.mkv"))
check(status == 0, f"interlaced: exit status 0 (got {status}: {err.strip()!r})")
if status == 0:
    _, frames = video_frames(os.path.join(work, "deinterlaced.mkv"))
    check(frames == 30, f"interlaced: {frames} frames out == 30 in")

stabilize_and_compare("preview", mp4, os.path.join(work, "preview.mp4"), "--preview", "-q")

text = os.path.join(work, "notes.txt")
with open(text, "w") as f:
    f.write("not a video\n" * 100)
audio_only = os.path.join(work, "audio-only.mp4")
subprocess.run(["gst-launch-1.0", "-q", "audiotestsrc", "num-buffers=30", "!", "avenc_aac", "!", "aacparse",
                "!", "mp4mux", "!", "filesink", f"location={audio_only}"], check=True, timeout=60)
missing = os.path.join(work, "no-such-clip.mp4")
unwritable = os.path.join(work, "no-such-dir", "out.mp4")
for args, code, pattern in [
        ([missing, os.path.join(work, "x.mp4")], 1, rf"cannot read {re.escape(missing)}: No such file"),
        ([text, os.path.join(work, "x.mp4")], 1, rf"cannot read {re.escape(text)}: "),
        ([audio_only, os.path.join(work, "x.mp4")], 1, rf"{re.escape(audio_only)} has no video stream"),
        ([mp4, unwritable], 1, rf"cannot write {re.escape(unwritable)}: "),
        ([mp4, os.path.join(work, "x.avi")], 1, r"x\.avi: unknown container"),
        (["--props", "method=foo", mp4, os.path.join(work, "x.mp4")], 2, r"'foo' is not a valid value .*method"),
        ([mp4, mp4], 1, r"OUT is IN")]:
    status, err = run(*args, timeout=60)
    name = " ".join(os.path.basename(a) for a in args)
    check(status == code, f"{name}: exit status {code} (got {status})")
    check(re.search(pattern, err or "") is not None, f"{name}: says /{pattern}/ (said: {err.strip()!r})")

if failures:
    print(f"FAIL: {len(failures)} checks failed")
    sys.exit(1)
print("PASS")
