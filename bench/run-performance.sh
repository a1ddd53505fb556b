#!/usr/bin/env bash
# The speed table of docs/performance.md (issues 7 and 14), in one command:
#   - element frames per second for the default (method=kmeans, which is
#     kmeans-flow=dis-sparse), every method and every kmeans flow at
#     640x480, 1280x720 and 1920x1080, one core (taskset -c 0, threads=1):
#     raw I420 frames of a synthetic shaky scene with a moving object pushed
#     from appsrc, disstab, fakesink sync=false;
#   - the warp floor: the same element applying a recorded correction file
#     (transform-input, no estimation) for a rigid and for a pure
#     translation correction, and the rigid one with border=crop and
#     border=adaptive-zoom (the zoom is part of the same warp);
#   - ffmpeg's deshake on the same raw frames (read from a file), one thread;
#   - the speed-up of threads=2 over threads=1 on two cores;
#   - the core breakdown of method=kmeans (bench/bench_kmeans.cpp);
#   - the live check: a 1920x1080 30 fps videotestsrc is-live=true through
#     the default element into a clock-synced fakesink with QoS, one core,
#     600 frames, frames dropped counted (bench/bench_live.cpp), for the
#     default pattern (smpte) and for snow (texture everywhere), and the
#     CPU time of the same live source into the same sink without the
#     element (snow's random pixels cost videotestsrc far more than smpte's
#     bars: that part of the core is the source's, not the element's).
#
#   bench/run-performance.sh [frames]        (BUILD=build-dir, default build;
#                                             REPEAT=n best of n runs, default 2)
#   bench/run-performance.sh [frames] --write   also writes docs/performance.md
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-200}
write=${2:-}
build=${BUILD:-build}
[ -d "$build" ] || meson setup "$build" --buildtype=release
ninja -C "$build" bench/bench-element bench/bench-kmeans bench/bench-live gst/libgstdisstab.so >/dev/null
export GST_PLUGIN_PATH="$PWD/$build/gst"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sizes=(640x480 1280x720 1920x1080)
# label|method|extra properties
variants=("kmeans (default: kmeans-flow=dis-sparse)|kmeans|"
          "kmeans kmeans-flow=dis-fine|kmeans|kmeans-flow=dis-fine"
          "kmeans kmeans-flow=farneback|kmeans|kmeans-flow=farneback"
          "kmeans kmeans-flow=dis|kmeans|kmeans-flow=dis"
          "block|block|" "phase|phase|" "harris|harris|" "anisotropy|anisotropy|")
default="kmeans (default: kmeans-flow=dis-sparse)"

# fps CPUS SIZE METHOD EXTRA -> "cpu_fps wall_fps", each the best of $repeat
# runs (the least disturbed one on a shared machine)
repeat=${REPEAT:-2}
fps() {
  local best_c=0 best_w=0 line c w
  for _ in $(seq "$repeat"); do
    line=$(taskset -c "$1" "$build/bench/bench-element" --size "$2" --frames "$frames" --method "$3" --extra "$4")
    c=$(sed -n 's/.*cpu_fps=\([0-9.]*\).*/\1/p' <<<"$line")
    w=$(sed -n 's/.* fps=\([0-9.]*\).*/\1/p' <<<"$line")
    best_c=$(awk -v a="$best_c" -v b="$c" 'BEGIN { print (b > a ? b : a) }')
    best_w=$(awk -v a="$best_w" -v b="$w" 'BEGIN { print (b > a ? b : a) }')
  done
  echo "$best_c $best_w"
}
cpu() { echo "${1% *}"; }
wall() { echo "${1#* }"; }
cell() { echo "$(cpu "$1") ($(wall "$1"))"; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "-" }'; }

declare -A F L S
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
start=$(date -u +%H:%M)
for size in "${sizes[@]}"; do
  w=${size%x*}; h=${size#*x}
  for v in "${variants[@]}"; do
    IFS='|' read -r label method extra <<<"$v"
    F[$label,$size]=$(fps 0 "$size" "$method" "threads=1 $extra")
  done
  # the floor: corrections recorded once, then applied without estimation
  "$build/bench/bench-element" --size "$size" --frames "$frames" --method kmeans \
    --extra "threads=1 transform-file=$tmp/rigid.csv" >/dev/null
  F[floor,$size]=$(fps 0 "$size" kmeans "threads=1 transform-input=$tmp/rigid.csv")
  F[floor-crop,$size]=$(fps 0 "$size" kmeans "threads=1 border=crop transform-input=$tmp/rigid.csv")
  F[floor-zoom,$size]=$(fps 0 "$size" kmeans "threads=1 border=adaptive-zoom transform-input=$tmp/rigid.csv")
  "$build/bench/bench-element" --size "$size" --frames "$frames" --method kmeans \
    --extra "threads=1 motion-model=translation transform-file=$tmp/shift.csv" >/dev/null
  F[floor-t,$size]=$(fps 0 "$size" kmeans "threads=1 transform-input=$tmp/shift.csv")
  # ffmpeg deshake on the same frames, raw from a file, one thread
  "$build/bench/bench-element" --size "$size" --frames "$frames" --dump "$tmp/raw.yuv"
  best_c=0; best_w=0
  for _ in $(seq "$repeat"); do
    b=$(taskset -c 0 ffmpeg -hide_banner -nostdin -benchmark -threads 1 -filter_threads 1 \
          -f rawvideo -pix_fmt yuv420p -s:v "$size" -r 30 -i "$tmp/raw.yuv" -vf deshake -f null - 2>&1 \
        | grep 'bench: utime')
    # bench: utime=1.234s stime=0.012s rtime=1.300s
    c=$(awk -v n="$frames" '{ split($2, u, "="); split($3, s, "="); printf "%.1f", n / (u[2] + s[2]) }' <<<"$b")
    w=$(awk -v n="$frames" '{ split($4, r, "="); printf "%.1f", n / r[2] }' <<<"$b")
    best_c=$(awk -v a="$best_c" -v b="$c" 'BEGIN { print (b > a ? b : a) }')
    best_w=$(awk -v a="$best_w" -v b="$w" 'BEGIN { print (b > a ? b : a) }')
  done
  F[deshake,$size]="$best_c $best_w"
  rm -f "$tmp/raw.yuv"
  # two threads on two cores against one thread on the same two cores
  for m in "kmeans|" "block|"; do
    IFS='|' read -r key extra <<<"$m"
    F[t1-$key,$size]=$(fps 0,1 "$size" "$key" "threads=1 $extra")
    F[t2-$key,$size]=$(fps 0,1 "$size" "$key" "threads=2 $extra")
  done
done
# the live check: one core, the element with its defaults
live_frames=${LIVE_FRAMES:-600}
for pattern in smpte snow; do
  L[$pattern]=$(taskset -c 0 "$build/bench/bench-live" --size 1920x1080 --fps 30 --frames "$live_frames" --pattern "$pattern")
  # the source alone: user + system CPU seconds of the same pipeline without disstab
  S[$pattern]=$( { TIMEFORMAT='%U %S'; time taskset -c 0 gst-launch-1.0 -q videotestsrc is-live=true \
      num-buffers="$live_frames" pattern="$pattern" \
      ! video/x-raw,format=I420,width=1920,height=1080,framerate=30/1 \
      ! fakesink sync=true qos=true >/dev/null 2>&1; } 2>&1 | awk -v n="$live_frames" '{printf "%.2f", 1000 * ($1 + $2) / n}')
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
{
  echo "Measured $(date -u +%Y-%m-%d) $start-$(date -u +%H:%M) UTC with \`bench/run-performance.sh $frames\`"
  echo "(BUILD=$build, release): $cpu, $(nproc) cores ($(lscpu | sed -n 's/^Thread(s) per core: *//p') thread(s) per core),"
  echo "$(free -g | awk '/Mem:/{print $2}') GiB, $(uname -sr); OpenCV $(pkg-config --modversion opencv4), GStreamer $(pkg-config --modversion gstreamer-1.0), $(ffmpeg -version | head -1 | cut -d' ' -f1-3)."
  echo "Load average (1/5/15 min) before: $load_before, after: $load_after (the machine is shared:"
  echo "every figure of one run was taken under the same load)."
  echo
  echo "### Frames per second, one core (\`taskset -c 0\`, \`threads=1\`), $frames frames"
  echo
  echo "Each cell: frames per CPU-second of the whole process (what the pipeline costs on its"
  echo "core, the figure the targets are checked on), and in parentheses frames per wall-clock"
  echo "second (which also holds the other work that ran on that core); each the best of $repeat runs."
  echo
  echo "| | ${sizes[0]} | ${sizes[1]} | ${sizes[2]} |"
  echo "|---|---|---|---|"
  for v in "${variants[@]}"; do
    IFS='|' read -r label method extra <<<"$v"
    echo "| \`method=$label\` | $(cell "${F[$label,${sizes[0]}]}") | $(cell "${F[$label,${sizes[1]}]}") | $(cell "${F[$label,${sizes[2]}]}") |"
  done
  echo "| warp floor, rigid correction (transform-input) | $(cell "${F[floor,${sizes[0]}]}") | $(cell "${F[floor,${sizes[1]}]}") | $(cell "${F[floor,${sizes[2]}]}") |"
  echo "| warp floor, rigid correction, border=crop | $(cell "${F[floor-crop,${sizes[0]}]}") | $(cell "${F[floor-crop,${sizes[1]}]}") | $(cell "${F[floor-crop,${sizes[2]}]}") |"
  echo "| warp floor, rigid correction, border=adaptive-zoom | $(cell "${F[floor-zoom,${sizes[0]}]}") | $(cell "${F[floor-zoom,${sizes[1]}]}") | $(cell "${F[floor-zoom,${sizes[2]}]}") |"
  echo "| warp floor, translation correction | $(cell "${F[floor-t,${sizes[0]}]}") | $(cell "${F[floor-t,${sizes[1]}]}") | $(cell "${F[floor-t,${sizes[2]}]}") |"
  echo "| ffmpeg \`-vf deshake\`, \`-threads 1\` | $(cell "${F[deshake,${sizes[0]}]}") | $(cell "${F[deshake,${sizes[1]}]}") | $(cell "${F[deshake,${sizes[2]}]}") |"
  echo
  echo "### Against ffmpeg deshake and the floor (CPU-time figures)"
  echo
  echo "| | ${sizes[0]} | ${sizes[1]} | ${sizes[2]} |"
  echo "|---|---|---|---|"
  for v in "${variants[@]}"; do
    IFS='|' read -r label method extra <<<"$v"
    row="| \`$label\` / deshake |"
    for s in "${sizes[@]}"; do row="$row $(ratio "$(cpu "${F[$label,$s]}")" "$(cpu "${F[deshake,$s]}")")x |"; done
    echo "$row"
  done
  for label in "floor-crop" "floor-zoom"; do
    row="| cost of the rigid floor with \`border=${label#floor-}\` / without |"
    [ "$label" = floor-zoom ] && row="| cost of the rigid floor with \`border=adaptive-zoom\` / without |"
    for s in "${sizes[@]}"; do row="$row $(ratio "$(cpu "${F[floor,$s]}")" "$(cpu "${F[$label,$s]}")")x |"; done
    echo "$row"
  done
  for label in block "kmeans kmeans-flow=dis" "$default" "kmeans kmeans-flow=farneback"; do
    row="| cost of \`$label\` / cost of the rigid floor |"
    for s in "${sizes[@]}"; do row="$row $(ratio "$(cpu "${F[floor,$s]}")" "$(cpu "${F[$label,$s]}")")x |"; done
    echo "$row"
  done
  echo
  echo "### Two threads (\`taskset -c 0,1\`, both cores, threads=1 against threads=2, wall clock)"
  echo
  echo "| method | resolution | threads=1 fps | threads=2 fps | speed-up |"
  echo "|---|---|---|---|---|"
  for key in kmeans block; do
    for s in "${sizes[@]}"; do
      echo "| $key | $s | $(wall "${F[t1-$key,$s]}") | $(wall "${F[t2-$key,$s]}") | $(ratio "$(wall "${F[t2-$key,$s]}")" "$(wall "${F[t1-$key,$s]}")")x |"
    done
  done
  echo
  echo "### Live: 1920x1080 at 30 fps, is-live source, default element, one core"
  echo
  echo "\`taskset -c 0 $build/bench/bench-live --size 1920x1080 --fps 30 --frames $live_frames --pattern P\`:"
  echo "videotestsrc is-live=true ! disstab (defaults) ! fakesink sync=true qos=true. Dropped: frames the"
  echo "source produced that never left the element (QoS drops) plus the sink's own drops. CPU ms per"
  echo "frame: the whole process's CPU time (source, element, sink) over the frames produced, against the"
  echo "33.3 ms a frame may take: the room left on the core, which other load on the machine does not"
  echo "change (the drops it does). Source alone: the same source into the same sink without the"
  echo "element (\`gst-launch-1.0 videotestsrc is-live=true pattern=P ! ... ! fakesink sync=true\`, user +"
  echo "system time): what of the core the test source itself takes."
  echo
  echo "| pattern | frames | out of the element | dropped in the element | dropped by the sink | QoS messages | worst lateness ms | CPU ms per frame | of which the source alone |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for pattern in smpte snow; do
    l=${L[$pattern]}
    get() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$l"; }
    echo "| $pattern | $(get frames) | $(get element_out) | $(get dropped_in_element) | $(get sink_dropped) | $(get qos_messages) | $(get worst_lateness_ms) | $(get cpu_ms_per_frame) | ${S[$pattern]} |"
  done
  echo
  echo "### Core breakdown, method=kmeans (\`taskset -c 0 $build/bench/bench-kmeans 120\`)"
  echo
  taskset -c 0 "$build/bench/bench-kmeans" 120
} >"$tmp/table.md"
cat "$tmp/table.md"
if [ "$write" = "--write" ]; then
  # docs/performance.md keeps its text; the block between the markers is replaced.
  python3 - "$tmp/table.md" docs/performance.md <<'EOF'
import sys
table = open(sys.argv[1]).read()
doc = open(sys.argv[2]).read()
b, e = "<!-- run-performance begin -->\n", "<!-- run-performance end -->"
i, j = doc.index(b) + len(b), doc.index(e)
open(sys.argv[2], "w").write(doc[:i] + table + doc[j:])
EOF
  echo "wrote docs/performance.md"
fi
