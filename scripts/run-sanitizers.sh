#!/usr/bin/env bash
# The whole test suite built with AddressSanitizer + UndefinedBehaviorSanitizer
# (docs/reliability.md).
#
#   scripts/run-sanitizers.sh                 configure build-asan if needed, build, run every test
#   scripts/run-sanitizers.sh --suite element only the element tests (any `meson test` arguments)
#
# Environment: BUILD (default build-asan), JOBS (default 1: the build and the
# tests are heavy under the sanitizers), TIMEOUT_MULTIPLIER (default 6),
# NINJA_TARGETS (default: everything; e.g. the element test binaries and
# gst/libgstdisstab.so together with `--suite element`). The tests run what
# was just built (--no-rebuild), so a tree edited meanwhile does not restart
# the build.
#
# Any ASan report (heap overflow, use after free, leak) or UBSan report
# (halt_on_error) fails the test it happens in. GStreamer tools that are not
# built with ASan (gst-inspect-1.0 loading the sanitized plugin) get the ASan
# runtime preloaded by scripts/asan-wrapper.sh.
set -euo pipefail

cd "$(dirname "$0")/.."
BUILD=${BUILD:-build-asan}
JOBS=${JOBS:-1}
TIMEOUT_MULTIPLIER=${TIMEOUT_MULTIPLIER:-6}

if [ ! -f "$BUILD/build.ninja" ]; then
  meson setup "$BUILD" -Db_sanitize=address,undefined -Db_lundef=false \
    -Dbuildtype=debugoptimized
fi
# shellcheck disable=SC2086
ninja -C "$BUILD" -j"$JOBS" ${NINJA_TARGETS:-}

libasan=$(${CXX:-c++} -print-file-name=libasan.so)
# Leaks of GLib/GStreamer's process-lifetime state (the type system, the
# registry, the plugin loader) are not ours; lsan.supp lists them.
# fast_unwind_on_malloc=0: full allocation stacks through GLib/GStreamer
# (built without frame pointers), so that a leak can be told apart from
# library-lifetime state and attributed.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:fast_unwind_on_malloc=0:halt_on_error=1:detect_stack_use_after_return=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}
export DISSTAB_ASAN_RUNTIME="$libasan"
# The registries, built with leak detection off (scripts/lib/sanitizer-run.sh).
. scripts/lib/sanitizer-run.sh
prebuild_registries "$BUILD" "$libasan" ASAN_OPTIONS=detect_leaks=0

run_wrapped_tests "$BUILD" scripts/asan-wrapper.sh "$@"
