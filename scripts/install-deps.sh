#!/usr/bin/env bash
# Install the Debian packages disstab needs to build, test and run the demo.
# This is the one place the list lives; scripts/demo.sh and
# scripts/run-tests.sh call this script.
#
#   scripts/install-deps.sh          install whatever is missing (apt-get)
#   scripts/install-deps.sh --check  only report; exit 1 if anything is missing
#   scripts/install-deps.sh --list   print the package list
#
# Nothing is done (not even `apt-get update`) when everything is installed.
set -euo pipefail

PACKAGES=(
  # build
  meson ninja-build pkg-config g++ gcc
  # GStreamer: headers (gst-check ships in libgstreamer1.0-dev), tools, plugins
  libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev gstreamer1.0-tools
  gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-plugins-ugly
  gstreamer1.0-libav
  # h264parse/h265parse (disstab-stabilize remuxes without re-encoding)
  gstreamer1.0-plugins-bad
  # textoverlay (pango): the "input"/"stabilized" labels of the side by side
  gstreamer1.0-x
  # core library and tests
  libopencv-dev libeigen3-dev libgtest-dev
  # demo: encoding/inspection and the trajectory plot
  ffmpeg python3-numpy python3-matplotlib
  # examples/: RTSP serving from C and from Python (PyGObject)
  libgstrtspserver-1.0-dev gir1.2-gst-rtsp-server-1.0 python3-gi gir1.2-gstreamer-1.0
)

mode=install
case "${1:-}" in
  "") ;;
  --check) mode=check ;;
  --list) printf '%s\n' "${PACKAGES[@]}"; exit 0 ;;
  -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) echo "install-deps.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
esac

if ! command -v dpkg-query >/dev/null 2>&1; then
  echo "install-deps.sh: dpkg-query not found; this script is for Debian 12 (bookworm)." >&2
  echo "Install these packages (or your distribution's equivalents) by hand:" >&2
  printf '  %s\n' "${PACKAGES[@]}" >&2
  exit 1
fi

missing=()
for pkg in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true)
  if [ "$status" != "installed" ]; then
    missing+=("$pkg")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#PACKAGES[@]} Debian packages are installed."
  exit 0
fi

echo "install-deps.sh: missing Debian packages: ${missing[*]}"
if [ "$mode" = check ]; then
  exit 1
fi

if [ "$(id -u)" -eq 0 ]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1; then
  SUDO=(sudo)
else
  echo "install-deps.sh: not root and sudo is not available; install them as root:" >&2
  echo "  apt-get update && apt-get install -y --no-install-recommends ${missing[*]}" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y --no-install-recommends "${missing[@]}"
echo "install-deps.sh: installed ${missing[*]}"
