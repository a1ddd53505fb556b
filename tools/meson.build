# Tools. Installed (bin): disstab-stabilize and disstab-metrics; the rest
# are for the demo (scripts/demo.sh: the sample clip generator and the demo
# pipeline runner), the benchmarks and the tests, and are not installed.

disstab_make_sample = executable('disstab-make-sample', 'disstab-make-sample.cpp',
  dependencies : [disstab_core_dep],
  install : false)

disstab_demo = executable('disstab-demo', 'disstab-demo.c',
  dependencies : [gst_dep, gstvideo_dep],
  install : false)

# Stabilization quality metrics of any output video (docs/metrics.md).
# Installed: a user tool, for the output of any stabilizer.
disstab_metrics_tool = executable('disstab-metrics', 'disstab-metrics.cpp',
  dependencies : [disstab_metrics_dep],
  install : true)

# Peer comparison (bench/compare): a shake generator with ground truth and
# OpenCV's one-pass videostab as a peer. Not installed.
disstab_shake = executable('disstab-shake', 'disstab-shake.cpp',
  dependencies : [disstab_core_dep],
  install : false)

videostab_runner = executable('videostab-runner', 'videostab-runner.cpp',
  dependencies : [opencv_dep],
  install : false)

if get_option('tests').allowed()
  # A short clip, generated when the tools tests run.
  tools_sample = custom_target('tools-sample',
    output : ['tools-sample.avi', 'tools-sample-truth.csv'],
    command : [disstab_make_sample, '--frames', '45', '--size', '320x240',
               '--out', '@OUTPUT0@', '--truth', '@OUTPUT1@'],
    build_by_default : false)

  tools_env = environment()
  tools_env.set('GST_PLUGIN_PATH', meson.project_build_root() / 'gst')
  tools_env.set('GST_REGISTRY', meson.current_build_dir() / 'tools-registry.bin')

  test('make-sample-help', disstab_make_sample, args : ['--help'], suite : 'tools')
  test('make-sample-bad-size', disstab_make_sample, args : ['--size', '641x480'],
    should_fail : true, suite : 'tools')

  # The demo pipeline end to end on the element: decode, tee, stabilize,
  # compose side by side, encode, and one CSV row per frame.
  test('demo-pipeline', disstab_demo,
    args : [tools_sample[0],
            meson.current_build_dir() / 'tools-demo.mp4',
            '--csv', meson.current_build_dir() / 'tools-demo.csv',
            '--expect-frames', '45', '--quiet'],
    depends : [tools_sample],
    env : tools_env,
    timeout : 120,
    suite : 'tools')
endif

if get_option('tests').allowed()
  # disstab-shake and videostab-runner (tests/tools/check_shake.py): truth
  # format and consistency, determinism, presets, y4m, zoom margin, errors.
  test('shake-help', disstab_shake, args : ['--help'], suite : 'tools')
  test('shake-bad-profile', disstab_shake, args : ['--synthetic', '--profile', 'nope'],
    should_fail : true, suite : 'tools')
  test('videostab-runner-help', videostab_runner, args : ['--help'], suite : 'tools')
  system_python = find_program('/usr/bin/python3', required : false)
  if system_python.found()
    test('shake-checks', system_python,
      args : [meson.project_source_root() / 'tests' / 'tools' / 'check_shake.py',
              disstab_shake, videostab_runner],
      timeout : 120,
      suite : 'tools')
  endif
endif

# The one-command file stabilizer (README, "Stabilize a file"): installed.
disstab_stabilize = executable('disstab-stabilize', 'disstab-stabilize.c',
  dependencies : [gst_dep, gstvideo_dep],
  install : true)

if get_option('tests').allowed() and system_python.found()
  # disstab-stabilize end to end (tests/tools/check_stabilize.py): frames
  # kept, audio bit-exact, progress, no stall with look-ahead, errors.
  test('stabilize-checks', system_python,
    args : [meson.project_source_root() / 'tests' / 'tools' / 'check_stabilize.py',
            disstab_stabilize, tools_sample[0], meson.current_build_dir() / 'stabilize-checks'],
    depends : [tools_sample],
    env : tools_env,
    timeout : 300,
    suite : 'tools')
endif
