#!/usr/bin/env bash
# The test suite built with ThreadSanitizer (docs/reliability.md).
#
#   scripts/run-tsan.sh                  configure build-tsan if needed, build, check the
#                                        set-up, run every test
#   scripts/run-tsan.sh --suite element  only the element tests (any `meson test` arguments)
#
# Environment: BUILD (default build-tsan), JOBS (default 1), TIMEOUT_MULTIPLIER
# (default 10).
#
# Debian's GLib, GStreamer, OpenCV and TBB are not built with TSan, so
# GMutex and GCond (futex-based; GST_OBJECT_LOCK is a GMutex) would be
# invisible to it and every property access would be reported as a race:
# the test processes preload tests/tsan/glib_mutex_annotations.c, which
# annotates them (scripts/tsan-wrapper.sh). disstab's own parallel loops
# run on its WorkerPool (src/util/worker_pool.cpp: std::thread, std::mutex,
# std::condition_variable, all seen by TSan), not on OpenCV's TBB workers.
# tests/tsan/tsan_self_check.cpp checks both first, and checks that a real
# race is still reported; the run stops if the set-up does not do its job.
# Any report in a test (TSan exits 66) fails that test.
set -euo pipefail

cd "$(dirname "$0")/.."
BUILD=${BUILD:-build-tsan}
JOBS=${JOBS:-1}
TIMEOUT_MULTIPLIER=${TIMEOUT_MULTIPLIER:-10}

if [ ! -f "$BUILD/build.ninja" ]; then
  meson setup "$BUILD" -Db_sanitize=thread -Db_lundef=false -Dbuildtype=debugoptimized
fi
ninja -C "$BUILD" -j"$JOBS"

export DISSTAB_TSAN_RUNTIME=$(${CXX:-c++} -print-file-name=libtsan.so)
export DISSTAB_TSAN_ANNOTATIONS="$PWD/$BUILD/tests/tsan/libglib-mutex-annotations.so"
# ignore_noninstrumented_modules: the memory accesses of intercepted calls
# (free, memcpy, ...) made from libraries not built with TSan are not
# checked. Those libraries hand memory between threads with atomics TSan
# cannot see (GstMiniObject reference counts, GThreadPool's queue, OpenCV's
# TBB loops), so each such free would be reported against the thread that
# filled the memory. Their synchronisation (pthread mutexes, the annotated
# GMutex) still counts, and every access from disstab's code is checked.
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=0:exitcode=66:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$PWD/scripts/tsan.supp}
# GLib 2.74's slice allocator recycles memory behind TSan's back.
export G_SLICE=always-malloc

# 1. The set-up sees GMutex, GCond and the stripes' hand-off, and still
#    reports a real race.
check="$BUILD/tests/tsan/tsan-self-check"
expect() {  # expect <exit status> <mode> [no-annotations]
  local want=$1 mode=$2 got=0 preload=$DISSTAB_TSAN_ANNOTATIONS
  [ "${3:-}" = no-annotations ] && preload=
  LD_PRELOAD="$preload" "$check" "$mode" >"$BUILD/tsan-self-check-$mode${3:+-$3}.log" 2>&1 || got=$?
  if [ "$got" != "$want" ]; then
    echo "run-tsan.sh: self-check $mode ${3:-}: exit $got, expected $want (log: $BUILD/tsan-self-check-$mode${3:+-$3}.log)" >&2
    exit 1
  fi
  echo "run-tsan.sh: self-check $mode ${3:-}: exit $got as expected"
}
expect 0 gmutex-guarded
expect 66 gmutex-guarded no-annotations
expect 0 grecmutex-guarded
expect 0 gcond-handoff
expect 66 unguarded
expect 0 stripes-handoff
expect 66 stripes-race
expect 66 raw-stripes-handoff

# 2. The registries the tests use, built first with reports off
#    (scripts/lib/sanitizer-run.sh): scanning loads every system
#    plugin (OpenNI2, DirectFB, ...), whose own locking is not ours.
. scripts/lib/sanitizer-run.sh
prebuild_registries "$BUILD" "$DISSTAB_TSAN_RUNTIME:$DISSTAB_TSAN_ANNOTATIONS" TSAN_OPTIONS=report_bugs=0

# 3. The tests.
run_wrapped_tests "$BUILD" scripts/tsan-wrapper.sh "$@"
