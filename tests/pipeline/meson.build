# End-to-end pipelines with real encoders, RTP over the loopback interface
# and a muxed file (docs/reliability.md). Plain GStreamer programs: exit 77
# (skipped) when a plugin they need is not installed.
gio_dep = dependency('gio-2.0', required : false)
if not gio_dep.found()
  subdir_done()
endif

pipeline_env = environment()
pipeline_env.set('GST_PLUGIN_PATH_1_0', gst_plugin_build_dir)
pipeline_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', gst_dep.get_variable('pluginsdir'))
pipeline_env.set('GST_REGISTRY', meson.current_build_dir() / 'registry.bin')

test_rtp_loopback = executable('test_rtp_loopback', 'test_rtp_loopback.cpp',
  dependencies : [gst_dep, gio_dep])

# 120 live frames each (4 s of real time), then the file is played back.
test('pipeline-rtp-loopback', test_rtp_loopback,
  depends : gstdisstab,
  env : pipeline_env,
  suite : 'pipeline',
  timeout : 120)
test('pipeline-rtp-loopback-loss', test_rtp_loopback,
  args : ['--loss', '0.05'],
  depends : gstdisstab,
  env : pipeline_env,
  suite : 'pipeline',
  timeout : 120)

# Several elements with different `threads` in one process, 20 times
# (issue 13: a process-wide cv::setNumThreads crashed about 1 run in 4).
test_multi_instance = executable('test_multi_instance', 'test_multi_instance.cpp',
  dependencies : [gst_dep])
test('pipeline-multi-instance', test_multi_instance,
  args : ['20'],
  depends : gstdisstab,
  env : pipeline_env,
  suite : 'pipeline',
  timeout : 300)

# Added latency per frame (docs/reliability.md): not tests, benchmarks.
#   meson test -C build --benchmark --suite latency
measure_latency = executable('measure_latency', 'measure_latency.cpp',
  dependencies : [gst_dep])
foreach size : [[640, 480, 300], [1920, 1080, 150]]
  foreach element : ['identity', 'disstab', 'disstab threads=1', 'disstab method=block', 'disstab method=phase',
                     'disstab method=harris', 'disstab method=anisotropy',
                     'disstab kmeans-flow=dis']
    benchmark('latency-@0@x@1@-@2@'.format(size[0], size[1], element.replace(' ', '-').replace('=', '-')),
      measure_latency,
      args : ['--width', size[0].to_string(), '--height', size[1].to_string(),
              '--frames', size[2].to_string(), '--element', element],
      depends : gstdisstab,
      env : pipeline_env,
      suite : 'latency',
      timeout : 600)
  endforeach
endforeach

# Soak driver for scripts/soak.sh: not run by `meson test`.
soak = executable('soak', 'soak.cpp', dependencies : [gst_dep])
