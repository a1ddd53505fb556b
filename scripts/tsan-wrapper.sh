#!/usr/bin/env bash
# meson test --wrapper for scripts/run-tsan.sh: every test process gets the
# GMutex/GCond annotations (tests/tsan/glib_mutex_annotations.c) preloaded,
# and executables not built with TSan (gst-inspect-1.0, python3) get the
# TSan runtime first, so that they can load the instrumented plugin.
preload="$DISSTAB_TSAN_ANNOTATIONS"
if ! ldd "$1" 2>/dev/null | grep -q libtsan; then
  preload="$DISSTAB_TSAN_RUNTIME:$preload"
fi
export LD_PRELOAD="$preload${LD_PRELOAD:+:$LD_PRELOAD}"
exec "$@"
