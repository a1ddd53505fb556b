#!/usr/bin/python3
"""Jitter against latency for docs/smoothing.md: one panel per disstab-shake
profile and one for their mean, one line per planner family, the Gaussian
references dashed, vid.stab as points. Input: the CSV of
`smoother-tradeoff --csv FILE` (true camera paths); optionally bench/compare's
results.json, whose vid.stab (and disstab) true jitter on the same generated
clips is drawn as measured points (with estimation error).

    /usr/bin/python3 bench/plot_tradeoff.py TRADEOFF.csv docs/img/smoothing-tradeoff.png \
        [--compare bench/results/latest/results.json]
"""
import argparse
import csv
import json
import math

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import matplotlib.ticker

CLIP_X = 45  # where "whole clip" sits on the latency axis


def x_of(latency, frames):
    return CLIP_X if latency == "clip" else int(frames)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--compare", help="bench/compare results.json: measured vid.stab points")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.csv)))
    profiles = list(dict.fromkeys(r["profile"] for r in rows))
    families = list(dict.fromkeys(r["family"] for r in rows if r["family"] != "none"))
    measured = {}
    if a.compare:
        res = json.load(open(a.compare))
        for r in res["rows"]:
            j = (r.get("metrics") or {}).get("true_residual_jitter_px")
            if r["stabilizer"] == "vid.stab" and isinstance(j, (int, float)):
                measured[r["clip"]] = j
    panels = profiles + ["mean over profiles"]
    cols = 3
    nrows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(13, 3.6 * nrows), squeeze=False)
    cmap = plt.get_cmap("tab10")
    for k, (ax, panel) in enumerate(zip(axes.flat, panels)):
        for i, fam in enumerate(families):
            pts = {}
            for r in rows:
                if r["family"] != fam or (panel != panels[-1] and r["profile"] != panel):
                    continue
                key = (x_of(r["latency"], r["latency_frames"]), r["planner"])
                pts.setdefault(key, []).append(float(r["true_jitter_px"]))
            if not pts:
                continue
            xy = sorted((x, sum(v) / len(v)) for (x, _), v in pts.items())
            ref = any(r["family"] == fam and r["reference"] == "1" for r in rows)
            if fam == "vid.stab":
                ax.plot([p[0] for p in xy], [p[1] for p in xy], "k*", ms=11,
                        label="vid.stab smoothing=15, emulated on the true path")
                continue
            single = len({p[0] for p in xy}) == 1  # e.g. a causal reference: a point
            ax.plot([p[0] for p in xy], [p[1] for p in xy], "" if single else ("--" if ref else "-"),
                    marker="D" if single else "o", ms=6 if single else 4, color=cmap(i % 10),
                    lw=1.2 if ref else 1.8, label=fam)
        if measured:
            vals = [measured[p] for p in profiles if p in measured] if panel == panels[-1] \
                else [measured[panel]] if panel in measured else []
            if vals and (panel != panels[-1] or len(vals) == len(profiles)):
                ax.plot([CLIP_X + 2], [sum(vals) / len(vals)], "kX", ms=9,
                        label="vid.stab two-pass, measured by bench/compare")
        ax.set_title(panel, fontsize=10)
        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xticks([0, 5, 10, 15, 30, CLIP_X])
        ax.set_xticklabels(["0", "5", "10", "15", "30", "whole\nclip"])
        ax.grid(True, which="both", alpha=0.3)
        if k % cols == 0:
            ax.set_ylabel("true jitter px (log)")
        if k >= len(panels) - cols:
            ax.set_xlabel("latency (frames of look-ahead)")
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    handles, labels = axes.flat[len(panels) - 1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8)
    fig.suptitle("Planners on the true camera path (no estimation error): jitter against latency",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.07, 1, 0.97))
    fig.savefig(a.png, dpi=90)
    print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
