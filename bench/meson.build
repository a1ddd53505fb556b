# implicit_include_directories is off: bench/compare (a script) would shadow
# the C++ standard header <compare>.
# Benchmarks: built with the project, run only on demand (bench/run-*.sh or
# `meson test -C build --benchmark`); never part of the test suite.
bench_kmeans = executable('bench-kmeans', 'bench_kmeans.cpp',
  dependencies : [disstab_core_dep], implicit_include_directories : false)
kmeans_ablation = executable('kmeans-ablation', 'kmeans_ablation.cpp',
  dependencies : [disstab_core_dep], implicit_include_directories : false)

kmeans_hard_scenes = executable('kmeans-hard-scenes', 'kmeans_hard_scenes.cpp',
  include_directories : include_directories('../tests/core'),
  dependencies : [disstab_core_dep], implicit_include_directories : false)

benchmark('kmeans-core-fps', bench_kmeans, args : ['120'], timeout : 600)
benchmark('kmeans-ablation', kmeans_ablation, args : ['60'], timeout : 600)

gstapp_dep = dependency('gstreamer-app-1.0', version : gst_req)
bench_element = executable('bench-element', 'bench_element.cpp',
  dependencies : [disstab_core_dep, gst_dep, gstapp_dep], implicit_include_directories : false)

# bench/reference/: the Gaussian reference paths (tests/core checks them).
# Only that folder goes on the include path: bench/ itself holds the script
# bench/compare, which would shadow <compare>.
smoother_tradeoff = executable('smoother-tradeoff', 'smoother_tradeoff.cpp',
  include_directories : include_directories('reference'),
  dependencies : [disstab_metrics_dep, disstab_core_dep], implicit_include_directories : false)
method_accuracy = executable('method-accuracy', 'method_accuracy.cpp',
  dependencies : [disstab_core_dep], implicit_include_directories : false)
benchmark('smoother-tradeoff', smoother_tradeoff, timeout : 600)
benchmark('method-accuracy', method_accuracy, args : ['60'], timeout : 1200)
# A live 1080p30 source through the element, dropped frames counted
# (bench/run-performance.sh).
bench_live = executable('bench-live', 'bench_live.cpp',
  dependencies : [gst_dep], implicit_include_directories : false)
# How much of real footage's frame-to-frame motion a rigid fit, a similarity
# and an affine leave unexplained against a homography (issue 12's motion
# models; docs/methods.md).
motion_models = executable('motion-models', 'motion_models.cpp',
  dependencies : [opencv_dep], implicit_include_directories : false)
