# Only in a ThreadSanitizer build (scripts/run-tsan.sh): GLib's GMutex and
# GCond made visible to TSan, preloaded into every test.
glib_mutex_annotations = shared_library('glib-mutex-annotations',
  'glib_mutex_annotations.c',
  dependencies : [dependency('glib-2.0'), meson.get_compiler('c').find_library('dl', required : false)])

# The set-up's own check: the synchronisation above is seen, and a real
# race is still reported (run first by scripts/run-tsan.sh).
tsan_self_check = executable('tsan-self-check', 'tsan_self_check.cpp',
  dependencies : [dependency('glib-2.0'), disstab_core_dep])
