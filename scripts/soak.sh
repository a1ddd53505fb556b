#!/usr/bin/env bash
# Soak test (docs/reliability.md): stream FRAMES frames through disstab with
# each method, recording resident memory, which must stay flat after the
# warm-up. A separate target: not part of `meson test`, it takes long.
#
#   scripts/soak.sh [BUILD_DIR]            100,000 frames per method at 320x240
#   FRAMES=20000 SIZE=160x120 scripts/soak.sh build
#   METHODS="kmeans phase" scripts/soak.sh
#   METHODS=kmeans PROPS="kmeans-flow=dis-fine" scripts/soak.sh
#
# Environment: FRAMES (100000), SIZE (320x240), METHODS (all five), PROPS
# (more element properties for every method, e.g. kmeans-flow=dis-fine),
# SAMPLE (frames between RSS samples, FRAMES/100), CHURN (frames between
# smoother/look-ahead/analysis-scale switches, 5000; 0: none),
# TOLERANCE_MB (8), OUT (BUILD_DIR/soak).
#
# Writes OUT/<method>.csv (frames, seconds, rss_kb) and OUT/summary.txt
# (one line per method and an RSS profile over the run); exits 1 if any
# method lost frames or grew after the warm-up.
set -euo pipefail

cd "$(dirname "$0")/.."
BUILD=${1:-build}
FRAMES=${FRAMES:-100000}
SIZE=${SIZE:-320x240}
METHODS=${METHODS:-kmeans block phase harris anisotropy}
SAMPLE=${SAMPLE:-$(( FRAMES / 100 > 0 ? FRAMES / 100 : 1 ))}
CHURN=${CHURN:-5000}
TOLERANCE_MB=${TOLERANCE_MB:-8}
OUT=${OUT:-$BUILD/soak}
W=${SIZE%x*}
H=${SIZE#*x}

[ -f "$BUILD/build.ninja" ] || { echo "soak.sh: no build in $BUILD (meson setup $BUILD)" >&2; exit 2; }
ninja -C "$BUILD" tests/pipeline/soak gst/libgstdisstab.so >/dev/null
mkdir -p "$OUT"
export GST_PLUGIN_PATH_1_0="$PWD/$BUILD/gst"
export GST_PLUGIN_SYSTEM_PATH_1_0="$(pkg-config --variable=pluginsdir gstreamer-1.0)"
export GST_REGISTRY="$(cd "$OUT" && pwd)/registry.bin"  # OUT may be relative or absolute

summary="$OUT/summary.txt"
{
  echo "# disstab soak: $FRAMES frames per method at ${W}x${H}, churn every $CHURN frames"
  echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(uname -srm), $(nproc) cores, $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
} >"$summary"
status=0
for m in $METHODS; do
  rc=0
  line=$("$BUILD/tests/pipeline/soak" --frames "$FRAMES" --width "$W" --height "$H" \
    --element "disstab method=$m${PROPS:+ $PROPS}" --sample "$SAMPLE" --churn "$CHURN" --tolerance-mb "$TOLERANCE_MB" \
    --csv "$OUT/$m.csv") || rc=$?
  echo "$line" | tee -a "$summary"
  [ "$rc" -eq 0 ] || status=1
  # RSS profile: the resident memory at every tenth of the run, MB
  awk -F, -v m="$m" 'NR > 1 {f[NR] = $1; r[NR] = $3; n = NR}
       END {printf "  %-10s RSS MB at 10%%..100%%:", m;
            for (i = 1; i <= 10; i++) {k = int(1 + (n - 1) * i / 10); printf " %.1f", r[k] / 1024}
            printf "\n"}' "$OUT/$m.csv" | tee -a "$summary"
done
echo "soak.sh: $( [ $status -eq 0 ] && echo PASSED || echo FAILED ) (details: $summary, $OUT/*.csv)"
exit $status
