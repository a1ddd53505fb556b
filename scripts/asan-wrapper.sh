#!/usr/bin/env bash
# meson test --wrapper for scripts/run-sanitizers.sh: executables that are
# not built with ASan (gst-inspect-1.0, python tools) get the ASan runtime
# preloaded so that they can load the sanitized plugin; sanitized test
# executables already have it first in their link order.
if [ -n "${DISSTAB_ASAN_RUNTIME:-}" ] && ! ldd "$1" 2>/dev/null | grep -q libasan; then
  # libstdc++ loaded at start-up too: ASan intercepts __cxa_throw only if
  # it is there when ASan initialises, and a C host (python3) loads it later
  # with the plugin ("CHECK failed: ... real___cxa_throw").
  export LD_PRELOAD="$DISSTAB_ASAN_RUNTIME:libstdc++.so.6${LD_PRELOAD:+:$LD_PRELOAD}"
  # the unsanitized host program's own allocations are not ours
  export ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0"
fi
exec "$@"
