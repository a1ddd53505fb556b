#!/usr/bin/env bash
# Generate the comparison clips: one shaken synthetic clip per disstab-shake
# preset, each with its ground truth, its clean (intended path) render and
# its parameters:
#   OUT/<profile>.avi  OUT/<profile>-truth.csv  OUT/<profile>-clean.avi
#   OUT/<profile>.json
# Deterministic: the same arguments give the same files.
#
# usage: bench/clips.sh [--build DIR] [--out DIR] [--frames N] [--size WxH]
#                       [--seed N] [--y4m] [PROFILE...]
#   --build DIR   meson build dir with tools/disstab-shake   [$BUILD_DIR or build]
#   --out DIR     where to write                            [bench/results/clips]
#   --frames N    frames per clip                           [150]
#   --size WxH    frame size                                [640x480]
#   --seed N      seed                                      [1]
#   --y4m         also write OUT/<profile>.y4m (lossless, for ffmpeg-side use)
#   PROFILE...    presets to generate [handheld-walk uav-vibration strong-shake
#                 pan moving-objects large-object-plain weak-texture
#                 extreme-shake whip-pan (the hard cases of issue 12)]
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=${BUILD_DIR:-build}
OUT=bench/results/clips
FRAMES=150
SIZE=640x480
SEED=1
Y4M=0
PROFILES=()

need() { [ $# -ge 2 ] || { echo "clips.sh: $1 needs a value" >&2; exit 2; }; }
while [ $# -gt 0 ]; do
  case "$1" in
    --build)  need "$@"; BUILD=$2; shift 2 ;;
    --out)    need "$@"; OUT=$2; shift 2 ;;
    --frames) need "$@"; FRAMES=$2; shift 2 ;;
    --size)   need "$@"; SIZE=$2; shift 2 ;;
    --seed)   need "$@"; SEED=$2; shift 2 ;;
    --y4m)    Y4M=1; shift ;;
    -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "clips.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
    *)  PROFILES+=("$1"); shift ;;
  esac
done
[ ${#PROFILES[@]} -gt 0 ] || PROFILES=(handheld-walk uav-vibration strong-shake pan moving-objects
  large-object-plain weak-texture extreme-shake whip-pan)

case "$BUILD" in /*) ;; *) BUILD=$ROOT/$BUILD ;; esac
SHAKE=$BUILD/tools/disstab-shake
[ -x "$SHAKE" ] || { echo "clips.sh: $SHAKE not found: build it (ninja -C $BUILD tools/disstab-shake)" >&2; exit 1; }
mkdir -p "$OUT"

for p in "${PROFILES[@]}"; do
  "$SHAKE" --synthetic --profile "$p" --frames "$FRAMES" --size "$SIZE" --seed "$SEED" \
    --out "$OUT/$p.avi" --truth "$OUT/$p-truth.csv" --clean "$OUT/$p-clean.avi" \
    --meta "$OUT/$p.json"
  if [ "$Y4M" = 1 ]; then
    "$SHAKE" --synthetic --profile "$p" --frames "$FRAMES" --size "$SIZE" --seed "$SEED" \
      --out "$OUT/$p.y4m" --truth "$OUT/$p-truth.y4m.csv" > /dev/null
    # Same seed, same shake: the truth must be identical.
    cmp -s "$OUT/$p-truth.csv" "$OUT/$p-truth.y4m.csv" \
      || { echo "clips.sh: $p: y4m truth differs (non-deterministic?)" >&2; exit 1; }
    rm -f "$OUT/$p-truth.y4m.csv"
  fi
done
