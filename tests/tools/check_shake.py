#!/usr/bin/python3
"""Checks of disstab-shake and videostab-runner (meson test suite 'tools').

    check_shake.py DISSTAB_SHAKE VIDEOSTAB_RUNNER

disstab-shake: deterministic for a seed; truth.csv has disstab-make-sample's
columns, one row per frame, motion columns consistent with the poses, the
intended path of the preset, the vibration at its frequency, the hard presets
(whip pan, 10 fps with a shutter, a textured object on a plain background), no borders
(least spare margin >= 0); y4m output is well formed; an image input gets the
zoom it needs and a too-small --zoom is refused; bad arguments fail.
videostab-runner: stabilizes a short clip into as many frames.
Only the standard library (and numpy if present for the vibration check).
"""

import csv
import json
import math
import os
import subprocess
import sys
import tempfile

HEADER = ("frame,pose_x,pose_y,pose_theta_deg,intended_x,intended_y,intended_theta_deg,"
          "motion_dx,motion_dy,motion_dtheta_deg")
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run(cmd, expect_ok=True):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if expect_ok and p.returncode != 0:
        print(f"command failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr}")
    return p


def compose(b, a):
    bx, by, ba = b
    ax, ay, aa = a
    c, s = math.cos(ba), math.sin(ba)
    return (c * ax - s * ay + bx, s * ax + c * ay + by, aa + ba)


def inverse(t):
    x, y, a = t
    c, s = math.cos(-a), math.sin(-a)
    return (-(c * x - s * y), -(s * x + c * y), -a)


def read_truth(path):
    with open(path) as f:
        header = f.readline().strip()
        rows = [dict(zip(header.split(","), map(float, line.split(",")))) for line in f]
    return header, rows


def main():
    shake, runner = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as d:
        j = lambda name: os.path.join(d, name)  # noqa: E731
        frames, w, h = 64, 160, 120
        base = [shake, "--synthetic", "--profile", "uav-vibration", "--frames", str(frames),
                "--size", f"{w}x{h}", "--seed", "3"]
        p1 = run(base + ["--out", j("a.avi"), "--truth", j("a.csv"), "--clean", j("a-clean.avi"),
                         "--meta", j("a.json")])
        p2 = run(base + ["--out", j("b.avi"), "--truth", j("b.csv")])
        check(p1.returncode == 0 and p2.returncode == 0, "uav-vibration synthetic clip written")
        if p1.returncode or p2.returncode:
            return
        check(open(j("a.csv")).read() == open(j("b.csv")).read(), "truth is deterministic")
        check(open(j("a.avi"), "rb").read() == open(j("b.avi"), "rb").read(),
              "video is deterministic")
        check(os.path.getsize(j("a-clean.avi")) > 1000, "clean render written")

        header, rows = read_truth(j("a.csv"))
        check(header == HEADER, "truth.csv has disstab-make-sample's columns")
        check(len(rows) == frames, f"truth.csv has {frames} rows")
        check([int(r["frame"]) for r in rows] == list(range(frames)), "frames numbered 0..N-1")
        pose = [(r["pose_x"], r["pose_y"], math.radians(r["pose_theta_deg"])) for r in rows]
        worst = 0.0
        for n in range(1, frames):
            m = compose(pose[n], inverse(pose[n - 1]))
            r = rows[n]
            worst = max(worst, abs(m[0] - r["motion_dx"]), abs(m[1] - r["motion_dy"]),
                        abs(math.degrees(m[2]) - r["motion_dtheta_deg"]))
        check(worst < 1e-4, f"motion columns = pose_n after inverse(pose_n-1) (worst {worst:.2g})")
        check(rows[0]["motion_dx"] == 0 and rows[0]["motion_dy"] == 0, "frame 0 has no motion")

        meta = json.load(open(j("a.json")))
        s = w / 640.0
        pan = meta["pan_px_per_frame"]
        check(abs(pan[0] - 1.2 * s) < 1e-9 and abs(pan[1] - 0.4 * s) < 1e-9,
              "preset amplitudes scale with the width")
        ok = all(abs(r["intended_x"] - pan[0] * r["frame"]) < 1e-5 and
                 abs(r["intended_y"] - pan[1] * r["frame"]) < 1e-5 for r in rows)
        check(ok, "intended path is the preset's pan")
        check(meta["least_spare_px"] >= 0, "no borders: least spare margin >= 0")
        check(meta["frames"] == frames and meta["profile"] == "uav-vibration", "meta JSON")

        # The vibration: the shake's spectrum peaks at 8.5 Hz (30 fps).
        try:
            import numpy as np
            sx = np.array([r["pose_x"] - r["intended_x"] for r in rows])
            spec = np.abs(np.fft.rfft(sx - sx.mean()))
            freqs = np.fft.rfftfreq(frames, 1 / 30.0)
            peak = freqs[int(np.argmax(spec[1:])) + 1]
            check(abs(peak - 8.5) < 1.0, f"shake spectrum peaks near 8.5 Hz ({peak:.2f} Hz)")
        except ImportError:
            print("skip vibration spectrum (no numpy)")

        # The hard presets of issue 12 (160x120: amplitudes scale by 1/4).
        p = run([shake, "--synthetic", "--profile", "whip-pan", "--frames", "90", "--size",
                 f"{w}x{h}", "--out", j("wp.avi"), "--truth", j("wp.csv"), "--meta", j("wp.json")])
        if p.returncode == 0:
            _, wp = read_truth(j("wp.csv"))
            steps = [wp[i]["intended_x"] - wp[i - 1]["intended_x"] for i in range(1, len(wp))]
            check(all(abs(v) < 1e-9 for v in steps[:59]), "whip-pan: still until frame 60")
            check(abs(max(steps) - 6.0) < 1e-4, f"whip-pan: peaks at 24/4 px/frame ({max(steps):.3f})")
            check(abs(wp[-1]["intended_x"] - wp[80]["intended_x"]) < 1e-9,
                  "whip-pan: stops after 16 frames")
        else:
            check(False, "whip-pan runs")
        p = run([shake, "--synthetic", "--profile", "extreme-shake", "--frames", "30", "--size",
                 f"{w}x{h}", "--out", j("es.avi"), "--truth", j("es.csv"), "--meta", j("es.json")])
        if p.returncode == 0:
            m = json.load(open(j("es.json")))
            check(m["fps"] == 10 and m["shutter"] == 0.5, "extreme-shake: 10 fps, half-frame shutter")
        else:
            check(False, "extreme-shake runs")
        p = run([shake, "--synthetic", "--profile", "large-object-plain", "--frames", "3", "--size",
                 f"{w}x{h}", "--grey", "--out", j("lo.y4m"), "--truth", j("lo.csv")])
        if p.returncode == 0:
            def luma(path):
                data = open(path, "rb").read()
                first = data.index(b"FRAME\n") + 6
                return data[first:first + w * h]
            y = luma(j("lo.y4m"))
            edge = [y[r * w + c] for r in range(h) for c in range(w)
                    if r < 0.08 * h or r >= 0.92 * h or c < 0.08 * w or c >= 0.92 * w]
            middle = [y[r * w + c] for r in range(int(0.4 * h), int(0.6 * h))
                      for c in range(int(0.4 * w), int(0.6 * w))]
            sd = lambda v: (sum((x - sum(v) / len(v)) ** 2 for x in v) / len(v)) ** 0.5
            check(sd(edge) < 6 and sd(middle) > 4 * sd(edge),
                  f"large-object-plain: plain edges (sd {sd(edge):.1f}), textured object "
                  f"(sd {sd(middle):.1f})")
        else:
            check(False, "large-object-plain runs")

        # y4m: header plus N frames of 4:2:0.
        p = run([shake, "--synthetic", "--profile", "strong-shake", "--frames", "5",
                 "--size", f"{w}x{h}", "--out", j("c.y4m"), "--truth", j("c.csv")])
        data = open(j("c.y4m"), "rb").read() if p.returncode == 0 else b""
        head = data.split(b"\n", 1)[0]
        check(head.startswith(b"YUV4MPEG2 W160 H120 F30:1"), "y4m header")
        check(len(data) == len(head) + 1 + 5 * (6 + w * h * 3 // 2), "y4m has 5 4:2:0 frames")

        # An image input (a binary PPM): auto zoom, and a too-small zoom refused.
        with open(j("still.ppm"), "wb") as f:
            f.write(b"P6 200 150 255\n")
            f.write(bytes(((x * 7 + y * 3) % 256 if c == 0 else (x * y) % 251 if c == 1 else
                           (x ^ y) % 256) for y in range(150) for x in range(200) for c in range(3)))
        p = run([shake, "--input", j("still.ppm"), "--profile", "strong-shake", "--frames", "20",
                 "--size", f"{w}x{h}", "--out", j("d.avi"), "--truth", j("d.csv"),
                 "--meta", j("d.json")])
        check(p.returncode == 0, "image input")
        if p.returncode == 0:
            m = json.load(open(j("d.json")))
            check(m["least_spare_px"] >= 0 and m["zoom_percent"] > 0,
                  f"image input zoomed {m['zoom_percent']:.1f}% with no border")
        p = run([shake, "--input", j("still.ppm"), "--profile", "strong-shake", "--frames", "20",
                 "--size", f"{w}x{h}", "--zoom", "0", "--out", j("e.avi"), "--truth", j("e.csv")],
                expect_ok=False)
        check(p.returncode != 0 and "too small" in p.stderr, "--zoom 0 refused for strong shake")
        for bad in (["--synthetic", "--profile", "nope"], ["--synthetic", "--input", "x.png"],
                    [], ["--synthetic", "--size", "161x120"], ["--synthetic", "--objects", "4"]):
            p = run([shake] + bad + ["--out", j("f.avi"), "--truth", j("f.csv")], expect_ok=False)
            check(p.returncode == 2, f"bad arguments fail: {' '.join(bad) or '(none)'}")

        # videostab-runner on the clip: as many frames out.
        p = run([runner, j("a.avi"), j("vs.avi")])
        check(p.returncode == 0 and f"{frames} frames" in p.stdout,
              f"videostab-runner: {p.stdout.strip()}")
        check(os.path.exists(j("vs.avi")) and os.path.getsize(j("vs.avi")) > 1000,
              "videostab-runner wrote its output")
        p = run([runner, j("missing.avi"), j("vs2.avi")], expect_ok=False)
        check(p.returncode != 0, "videostab-runner fails on a missing input")


if __name__ == "__main__":
    main()
    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
