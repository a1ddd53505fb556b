# Sourced by scripts/run-sanitizers.sh and scripts/run-tsan.sh: the steps
# both sanitizer runs share.
#
# prebuild_registries BUILD PRELOAD OPTION
#   Builds the plugin registries the tests use (element, pipeline, examples,
#   tools) with BUILD's instrumented plugin, before the tests run, with the
#   sanitizer runtime(s) PRELOAD (colon-separated) loaded into gst-inspect-1.0
#   and the environment assignment OPTION (the sanitizer's reports off).
#   Why: scanning loads every system plugin, whose own leaks and locking are
#   not ours; and the scan runs in-process (GST_REGISTRY_FORK=no, also
#   exported for the tests), because the plugin scanner is not instrumented
#   and would blacklist the plugin.
prebuild_registries() {
  local build=$1 preload=$2 option=$3 reg plugins_dir
  export GST_REGISTRY_FORK=no
  plugins_dir=$(pkg-config --variable=pluginsdir gstreamer-1.0)
  for reg in tests/element/registry.bin tests/pipeline/registry.bin examples/examples-registry.bin \
             tools/tools-registry.bin; do
    [ -d "$build/$(dirname "$reg")" ] || continue
    rm -f "$build/$reg"
    env GST_REGISTRY="$PWD/$build/$reg" GST_PLUGIN_PATH_1_0="$PWD/$build/gst" \
      GST_PLUGIN_SYSTEM_PATH_1_0="$plugins_dir" LD_PRELOAD="$preload" "$option" \
      gst-inspect-1.0 disstab >/dev/null ||
      { echo "$0: the instrumented plugin in $build does not load" >&2; return 1; }
  done
}

# run_wrapped_tests BUILD WRAPPER [meson test arguments]
#   Runs what BUILD holds (--no-rebuild: a tree edited meanwhile does not
#   restart the build) with every test command behind WRAPPER, $JOBS
#   processes, timeouts times $TIMEOUT_MULTIPLIER; prints where meson wrote
#   the log (meson names it after the wrapper) and returns meson's status.
run_wrapped_tests() {
  local build=$1 wrapper=$2 status=0
  shift 2
  meson test -C "$build" --no-rebuild --num-processes "$JOBS" --timeout-multiplier "$TIMEOUT_MULTIPLIER" \
    --wrapper "$PWD/$wrapper" --print-errorlogs "$@" || status=$?
  echo "$(basename "$0"): meson test exit status $status (log: $build/meson-logs/testlog-$(basename "$wrapper").txt)"
  return $status
}
