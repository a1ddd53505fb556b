#!/usr/bin/env bash
# Fingerprint what the element produces: for each (clip, settings) case, the
# MD5 of the output frames (raw I420, all of them in order) and of the transform file, one line a
# case. Two builds with the same fingerprint file are bit-identical on these
# cases, which is how a refactor shows that it changed no output:
#
#   scripts/output-fingerprint.sh --build build-before > before.txt
#   scripts/output-fingerprint.sh --build build > after.txt
#   diff before.txt after.txt
#
# Clips: the disstab-shake presets (generated, 90 frames 640x480) and, when
# ../shared/clips exists beside the checkout (developers' machines only), the
# first 90 frames of a few real clips. Not a test: CI has no real clips.
#
# usage: scripts/output-fingerprint.sh [--build DIR] [--frames N] [--quick]
#   --quick  only the generated clips and the five methods at their defaults
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=build
FRAMES=90
QUICK=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD=$2; shift 2 ;;
    --frames) FRAMES=$2; shift 2 ;;
    --quick) QUICK=1; shift ;;
    -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "output-fingerprint.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
case "$BUILD" in /*) ;; *) BUILD=$PWD/$BUILD ;; esac
[ -f "$BUILD/gst/libgstdisstab.so" ] || { echo "output-fingerprint.sh: no plugin in $BUILD/gst" >&2; exit 2; }

WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export GST_PLUGIN_PATH=$BUILD/gst
export GST_REGISTRY=$WORK/registry.bin

clips=()
for p in handheld-walk strong-shake pan moving-objects; do
  "$BUILD/tools/disstab-shake" --synthetic --profile "$p" --frames "$FRAMES" --size 640x480 \
    --out "$WORK/$p.avi" --truth "$WORK/$p-truth.csv" >/dev/null
  clips+=("$WORK/$p.avi")
done
SHARED=$ROOT/../shared/clips
if [ $QUICK = 0 ] && [ -d "$SHARED" ]; then
  for c in seattle_sculpture_walk.avi hippo_telephoto.mp4 drone_chase_indoor.mp4; do
    [ -f "$SHARED/$c" ] && clips+=("$SHARED/$c")
  done
fi

settings=("method=kmeans" "method=block" "method=phase" "method=harris" "method=anisotropy")
if [ $QUICK = 0 ]; then
  settings+=(
    "method=block smoother=kalman lookahead=10 kalman-process-noise=0.001 border=crop"
    "method=kmeans kmeans-flow=dis-fine"
    "method=phase smoother=moving-average lookahead=5 border=adaptive-zoom"
    "method=block compensation=reference border=fill-previous"
    "method=harris motion-model=similarity border=replicate"
    "method=block tripod=true"
    "method=block motion-model=translation max-shift-x=5 max-angle=0.5"
  )
fi

# Every clip is decoded once, single-threaded, to raw I420 (ffmpeg): the same
# bytes on every run and build, which decodebin's threaded decoders of the
# real clips do not guarantee.
raw_of() {
  local clip=$1 raw=$WORK/$(basename "$1").yuv
  if [ ! -f "$raw" ]; then
    ffmpeg -v error -threads 1 -i "$clip" -frames:v "$FRAMES" -pix_fmt yuv420p -f rawvideo "$raw"
  fi
  echo "$raw"
}

for clip in "${clips[@]}"; do
  name=$(basename "$clip")
  raw=$(raw_of "$clip")
  IFS=x read -r width height < <(ffprobe -v error -select_streams v:0 \
    -show_entries stream=width,height -of csv=p=0:s=x "$clip")
  for s in "${settings[@]}"; do
    trf=$WORK/t.trf
    rm -f "$trf" "$WORK/out.yuv"
    # shellcheck disable=SC2086
    gst-launch-1.0 -q filesrc location="$raw" ! \
      rawvideoparse width="$width" height="$height" format=i420 framerate=30/1 ! \
      disstab $s transform-file="$trf" ! \
      filesink location="$WORK/out.yuv" >/dev/null 2>"$WORK/err.txt" || {
        echo "$name | $s | FAILED: $(tail -1 "$WORK/err.txt")"; continue; }
    bytes=$(stat -c %s "$WORK/out.yuv")
    fsum=$(md5sum <"$WORK/out.yuv" | cut -c1-12)
    tsum=$(md5sum <"$trf" | cut -c1-12)
    echo "$name | $s | bytes $bytes | output $fsum | transforms $tsum"
  done
done
