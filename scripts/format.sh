#!/usr/bin/env bash
# Formats the C and C++ sources with clang-format (Debian: clang-format):
# GStreamer's C style (gst/.clang-format) for the element in gst/ and for the
# GStreamer C programs (tools/*.c, examples/*.c), the core's C++ style
# (.clang-format) for everything else: src/, tests/, bench/, the C++ tools.
#
#   scripts/format.sh           rewrite the files in place
#   scripts/format.sh --check   only list the files that are not formatted; exit 1 if any
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
command -v clang-format >/dev/null || { echo "format.sh: clang-format is not installed (apt-get install clang-format)" >&2; exit 2; }
check=0
[ "${1:-}" = --check ] && check=1

bad=0
while IFS= read -r f; do
  case "$f" in
    gst/*|tools/*.c|examples/*.c) style=file:gst/.clang-format ;;
    *) style=file:.clang-format ;;
  esac
  if [ $check = 1 ]; then
    clang-format --style="$style" "$f" | cmp -s - "$f" || { echo "$f"; bad=1; }
  else
    clang-format --style="$style" -i "$f"
  fi
done < <(git ls-files '*.c' '*.cpp' '*.h' '*.hpp')
exit $bad
