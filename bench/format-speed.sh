#!/usr/bin/env bash
# CPU time the disstab element spends per frame in each pixel format it
# accepts (docs/performance.md, "Speed per pixel format"). For each format,
# videotestsrc paints a moving pattern (smpte, 3 px a frame across, so that
# every frame is estimated and warped) straight in that format; the same
# pipeline without disstab is timed too and subtracted, so the figure is the
# element's alone: CPU milliseconds per frame (user + system, of the whole
# process, on one core with threads=1), which the machine's other load moves
# less than wall-clock time.
#
# Each figure is the best of --runs runs (default 2): on a shared machine
# the other load only ever adds time.
#
# usage: bench/format-speed.sh [--build DIR] [--frames N] [--size WxH] [--props "..."] [--runs N]
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=build
FRAMES=150
SIZE=1280x720
PROPS="method=block"
RUNS=2
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD=$2; shift 2 ;;
    --frames) FRAMES=$2; shift 2 ;;
    --size) SIZE=$2; shift 2 ;;
    --props) PROPS=$2; shift 2 ;;
    --runs) RUNS=$2; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "format-speed.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
case "$BUILD" in /*) ;; *) BUILD=$ROOT/$BUILD ;; esac
[ -f "$BUILD/gst/libgstdisstab.so" ] || { echo "format-speed.sh: no plugin in $BUILD/gst" >&2; exit 2; }
W=${SIZE%x*}; H=${SIZE#*x}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export GST_PLUGIN_PATH=$BUILD/gst GST_REGISTRY=$WORK/registry.bin

formats=(I420 YV12 NV12 NV21 NV16 NV61 NV24 Y41B Y42B Y444 YUY2 YVYU UYVY GRAY8
         RGB BGR RGBA BGRA RGBx BGRx I420_10LE I422_10LE Y444_10LE P010_10LE GRAY16_LE)

# CPU seconds (user + sys) of one pipeline, the best of $RUNS runs
cpu_seconds() {
  local best="" t
  for _ in $(seq "$RUNS"); do
    # shellcheck disable=SC2086
    /usr/bin/time -f "%U %S" -o "$WORK/time" taskset -c 0 gst-launch-1.0 -q \
      videotestsrc num-buffers="$FRAMES" pattern=smpte horizontal-speed=3 ! \
      "video/x-raw,format=$1,width=$W,height=$H,framerate=30/1" ! $2 fakesink sync=false \
      >/dev/null 2>"$WORK/err" || { echo "format-speed.sh: $1 failed: $(tail -1 "$WORK/err")" >&2; exit 1; }
    t=$(awk '{print $1 + $2}' "$WORK/time")
    if [ -z "$best" ] || awk -v a="$t" -v b="$best" 'BEGIN{exit !(a < b)}'; then best=$t; fi
  done
  echo "$best"
}

echo "disstab $PROPS threads=1, ${W}x${H}, $FRAMES frames, best of $RUNS runs; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| format | element, ms/frame (CPU) | element, frames per CPU-second | source alone, ms/frame |"
echo "|---|---|---|---|"
for f in "${formats[@]}"; do
  base=$(cpu_seconds "$f" "")
  # shellcheck disable=SC2086
  with=$(cpu_seconds "$f" "disstab $PROPS threads=1 !")
  awk -v f="$f" -v a="$with" -v b="$base" -v n="$FRAMES" \
    'BEGIN { e = 1000 * (a - b) / n; printf "| %s | %.2f | %.0f | %.2f |\n", f, e, (e > 0 ? 1000 / e : 0), 1000 * b / n }'
done
echo
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
