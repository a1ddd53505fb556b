#!/usr/bin/env bash
# Build the Debian package gstreamer1.0-disstab and check it, without
# touching the system:
#   1. install what the build needs (scripts/install-deps.sh for the
#      project's packages, then debhelper, dpkg-dev, fakeroot);
#   2. copy the checkout (tracked and untracked, not ignored) to a scratch
#      directory and run `dpkg-buildpackage -b -us -uc` there, so no
#      obj-*/ or debian/ build state lands in the checkout;
#   3. unpack the .deb into a scratch root (dpkg-deb -x) and check that
#      GStreamer finds the element in the package's plugin directory alone
#      (GST_PLUGIN_SYSTEM_PATH pointing into it) and that the packaged
#      disstab-stabilize stabilizes a generated clip with an audio track;
#   4. as root, where mount namespaces are allowed: `apt-get install` the
#      .deb into a throw-away overlay of /usr, /etc and /var (unshare -m;
#      gone when the check ends) and run `gst-inspect-1.0 disstab` there
#      with no GST_PLUGIN_PATH at all (and its presets, with no
#      GST_PRESET_PATH).
# The .deb is left in build-deb/ (or --out DIR). Takes a few minutes: not
# part of the test suite.
#
# --check-only DEB skips 1 and 2 and checks a package built before.
#
# usage: scripts/build-deb.sh [--out DIR] [--keep] [--no-install-check] [--check-only DEB]
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
OUT=$ROOT/build-deb
KEEP=0
INSTALL_CHECK=1
CHECK_ONLY=
while [ $# -gt 0 ]; do
  case "$1" in
    --out) [ $# -ge 2 ] || { echo "build-deb.sh: --out needs a value" >&2; exit 2; }
           mkdir -p "$2"; OUT=$(cd "$2" && pwd); shift 2 ;;
    --keep) KEEP=1; shift ;;
    --no-install-check) INSTALL_CHECK=0; shift ;;
    --check-only) [ $# -ge 2 ] && [ -f "$2" ] || { echo "build-deb.sh: --check-only needs a .deb" >&2; exit 2; }
                  CHECK_ONLY=$(cd "$(dirname "$2")" && pwd)/$(basename "$2"); shift 2 ;;
    -h|--help) sed -n '2,23p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "build-deb.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
done

step() { printf '\n== %s\n' "$*"; }
fail() { echo "build-deb.sh: FAIL: $*" >&2; exit 1; }
t0=$(date +%s)

SCRATCH=$(mktemp -d "${TMPDIR:-/tmp}/disstab-deb.XXXXXX")
cleanup() { if [ "$KEEP" = 1 ]; then echo "scratch kept: $SCRATCH"; else rm -rf "$SCRATCH"; fi; }
trap cleanup EXIT

if [ -n "$CHECK_ONLY" ]; then
  DEB=$CHECK_ONLY
else
  step "Build dependencies"
  "$ROOT/scripts/install-deps.sh"
  missing=()
  for pkg in debhelper dpkg-dev fakeroot; do
    [ "$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true)" = installed ] || missing+=("$pkg")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    SUDO=(); [ "$(id -u)" -eq 0 ] || SUDO=(sudo)
    "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
  fi
  (cd "$ROOT" && dpkg-checkbuilddeps) || fail "build dependencies of debian/control are missing"

  step "dpkg-buildpackage -b -us -uc (in $SCRATCH/src)"
  mkdir -p "$SCRATCH/src"
  (cd "$ROOT" && git ls-files -z --cached --others --exclude-standard | \
     while IFS= read -r -d '' f; do [ -e "$f" ] && printf '%s\0' "$f"; done | \
     tar --null -T - -cf -) | tar -xf - -C "$SCRATCH/src"
  (cd "$SCRATCH/src" && DEB_BUILD_OPTIONS="parallel=${JOBS:-2}" dpkg-buildpackage -b -us -uc) \
    > "$SCRATCH/build.log" 2>&1 || { tail -40 "$SCRATCH/build.log"; fail "dpkg-buildpackage failed (log above)"; }
  tail -5 "$SCRATCH/build.log"
  shopt -s nullglob
  debs=("$SCRATCH"/gstreamer1.0-disstab_*.deb)
  [ ${#debs[@]} -eq 1 ] || fail "expected one gstreamer1.0-disstab_*.deb, got ${#debs[@]}"
  DEB=${debs[0]}
  mkdir -p "$OUT"
  cp "$DEB" "$OUT/"
  DEB=$OUT/$(basename "$DEB")
fi
echo "package: $DEB"
dpkg-deb --info "$DEB" | sed -n '/Package:/,/Description:/p'
dpkg-deb --contents "$DEB"

step "Layout"
MULTIARCH=$(dpkg-architecture -qDEB_HOST_MULTIARCH)
PLUGINDIR=/usr/lib/$MULTIARCH/gstreamer-1.0
GST_SYSTEM_PLUGINDIR=$(pkg-config --variable=pluginsdir gstreamer-1.0)
[ "$PLUGINDIR" = "$GST_SYSTEM_PLUGINDIR" ] || fail "GStreamer's plugin directory is $GST_SYSTEM_PLUGINDIR, not $PLUGINDIR"
for f in ".$PLUGINDIR/libgstdisstab.so" ./usr/bin/disstab-stabilize ./usr/bin/disstab-metrics \
         ./usr/share/gstreamer-1.0/presets/GstDisstab.prs; do
  dpkg-deb --contents "$DEB" | awk '{print $6}' | grep -qx "$f" || fail "$f is not in the package"
  echo "ok  $f"
done

step "The unpacked package, alone (dpkg-deb -x)"
ROOTFS=$SCRATCH/root
dpkg-deb -x "$DEB" "$ROOTFS"
# Only the package's plugin directory: the element must come from it.
export GST_REGISTRY=$SCRATCH/registry-alone.bin
unset GST_PLUGIN_PATH GST_PLUGIN_PATH_1_0
GST_PLUGIN_SYSTEM_PATH=$ROOTFS$PLUGINDIR gst-inspect-1.0 disstab > "$SCRATCH/inspect.txt" \
  || fail "gst-inspect-1.0 does not find disstab in the unpacked package"
grep -E '^  (Filename|Version|License)' "$SCRATCH/inspect.txt" | head -3
grep -q "$ROOTFS$PLUGINDIR/libgstdisstab.so" "$SCRATCH/inspect.txt" || fail "the element did not come from the package"

step "disstab-stabilize from the package"
export GST_REGISTRY=$SCRATCH/registry.bin
export GST_PLUGIN_SYSTEM_PATH=$ROOTFS$PLUGINDIR:$GST_SYSTEM_PLUGINDIR
CLIP=$SCRATCH/clip.mp4
gst-launch-1.0 -q videotestsrc num-buffers=60 pattern=ball ! video/x-raw,width=320,height=240,framerate=30/1 ! \
  x264enc speed-preset=ultrafast ! h264parse ! mp4mux name=m ! filesink location="$CLIP" \
  audiotestsrc num-buffers=90 samplesperbuffer=1024 ! audio/x-raw,rate=48000 ! avenc_aac ! aacparse ! m.
"$ROOTFS/usr/bin/disstab-stabilize" --progress "$CLIP" "$SCRATCH/steady.mp4" \
  || fail "disstab-stabilize failed"
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$SCRATCH/steady.mp4")
audio=$(ffprobe -v error -select_streams a -show_entries stream=codec_name -of csv=p=0 "$SCRATCH/steady.mp4")
echo "steady.mp4: $frames video frames, audio: $audio"
[ "$frames" = 60 ] && [ "$audio" = aac ] || fail "expected 60 video frames and the AAC track"
"$ROOTFS/usr/bin/disstab-metrics" --output "$SCRATCH/steady.mp4" --max-frames 20 > "$SCRATCH/metrics.txt" \
  || fail "disstab-metrics failed"
unset GST_PLUGIN_SYSTEM_PATH

step "apt-get install into a throw-away overlay, then gst-inspect-1.0 disstab with no GST_PLUGIN_PATH"
if [ "$INSTALL_CHECK" = 0 ]; then
  echo "skipped (--no-install-check)"
elif [ "$(id -u)" -ne 0 ] || ! unshare -m true 2>/dev/null; then
  echo "skipped: needs root and mount namespaces (unshare -m); install it yourself: sudo apt install $DEB"
else
  mkdir -p "$SCRATCH/overlay"
  unshare -m env SCRATCH="$SCRATCH" DEB="$DEB" PLUGINDIR="$PLUGINDIR" bash -euo pipefail -c '
    mount --make-rprivate /
    for d in usr etc var; do
      mkdir -p "$SCRATCH/overlay/$d/up" "$SCRATCH/overlay/$d/work"
      mount -t overlay overlay -o "lowerdir=/$d,upperdir=$SCRATCH/overlay/$d/up,workdir=$SCRATCH/overlay/$d/work" "/$d"
    done
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "$DEB" > "$SCRATCH/apt.log" 2>&1 \
      || { tail -20 "$SCRATCH/apt.log"; exit 1; }
    grep -E "^(Setting up|Unpacking) gstreamer1.0-disstab" "$SCRATCH/apt.log"
    ls -l "$PLUGINDIR/libgstdisstab.so" /usr/bin/disstab-stabilize
    env -u GST_PLUGIN_PATH -u GST_PLUGIN_PATH_1_0 -u GST_PLUGIN_SYSTEM_PATH -u GST_PLUGIN_SYSTEM_PATH_1_0 -u GST_PRESET_PATH \
      GST_REGISTRY="$SCRATCH/registry-installed.bin" gst-inspect-1.0 disstab > "$SCRATCH/inspect-installed.txt"
    grep -E "^  (Filename|Version)" "$SCRATCH/inspect-installed.txt" | head -2
    # (/lib is /usr/lib on a merged-/usr system: either spelling.)
    grep -Eq "^  Filename +(/usr)?${PLUGINDIR#/usr}/libgstdisstab.so$" "$SCRATCH/inspect-installed.txt"
    # the presets, from the installed file (no GST_PRESET_PATH either)
    grep -A3 "^Presets:" "$SCRATCH/inspect-installed.txt"
    for p in live balanced steadiest; do grep -q "^  \"$p\"" "$SCRATCH/inspect-installed.txt"; done
  ' || fail "the installed package: gst-inspect-1.0 disstab failed"
  echo "ok  installed with apt-get, found by gst-inspect-1.0 without GST_PLUGIN_PATH (overlay discarded)"
fi

step "Done in $(( $(date +%s) - t0 )) s: $DEB"
