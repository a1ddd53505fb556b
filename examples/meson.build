# Embedding disstab in applications (README, Examples): a C program and a
# Python (PyGObject) script that stabilize a stream, re-encode it and serve
# it over RTSP, printing each frame's motion and confidence. Not installed.
# Their tests play the served stream with rtspsrc (check_example.py) and
# skip (exit 77) when gst-rtsp-server or an element is missing.

rtsp_server_dep = dependency('gstreamer-rtsp-server-1.0', version : gst_req, required : false)
if rtsp_server_dep.found()
  disstab_rtsp = executable('disstab-rtsp', 'disstab-rtsp.c',
    dependencies : [gst_dep, rtsp_server_dep],
    install : false)
endif

examples_python = find_program('/usr/bin/python3', 'python3', required : false)
if get_option('tests').allowed() and examples_python.found()
  examples_env = environment()
  examples_env.set('GST_PLUGIN_PATH_1_0', gst_plugin_build_dir)
  examples_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', gst_dep.get_variable('pluginsdir'))
  examples_env.set('GST_REGISTRY', meson.current_build_dir() / 'examples-registry.bin')
  check_example = files('check_example.py')

  if rtsp_server_dep.found()
    examples_sample = custom_target('examples-sample',
      output : ['examples-sample.avi', 'examples-sample-truth.csv'],
      command : [disstab_make_sample, '--frames', '90', '--size', '320x240',
                 '--out', '@OUTPUT0@', '--truth', '@OUTPUT1@'],
      build_by_default : false)
    test('example-c-rtsp', examples_python,
      args : [check_example, '--frames', '30', '--',
              disstab_rtsp, '--file', examples_sample[0], '--props', 'border=adaptive-zoom'],
      depends : [gstdisstab, examples_sample, disstab_rtsp],
      env : examples_env,
      timeout : 180,
      suite : 'examples')
    # Failures are reported on the server side, with a non-zero exit: a
    # property value the element does not have (before serving) and a
    # missing file (the media's ERROR, once a client asks for the stream).
    test('example-c-rtsp-errors', examples_python,
      args : [check_example, '--expect-error', 'invalid pipeline: .*method.*foo', '--',
              disstab_rtsp, '--file', examples_sample[0], '--props', 'method=foo'],
      depends : [gstdisstab, examples_sample, disstab_rtsp],
      env : examples_env,
      timeout : 60,
      suite : 'examples')
    test('example-c-rtsp-missing-file', examples_python,
      args : [check_example, '--expect-error', 'ERROR from element filesrc',
              '--expect-error', 'No such file .*no-such-clip.avi', '--',
              disstab_rtsp, '--file', meson.current_build_dir() / 'no-such-clip.avi'],
      depends : [gstdisstab, disstab_rtsp],
      env : examples_env,
      timeout : 60,
      suite : 'examples')
  else
    test('example-c-rtsp', examples_python,
      args : [check_example, '--skip', 'gstreamer-rtsp-server-1.0 (libgstrtspserver-1.0-dev) not found'],
      suite : 'examples')
  endif

  # The Python example needs the GObject introspection data of GStreamer
  # and gst-rtsp-server at run time: check_example.py skips it otherwise.
  gi_check = run_command(examples_python, '-c',
    'import gi; gi.require_version("Gst", "1.0"); gi.require_version("GstRtspServer", "1.0")',
    check : false)
  # It is run as a user runs it, through its #!/usr/bin/python3 line.
  examples_python_script = files('disstab_rtsp.py')
  if gi_check.returncode() == 0
    test('example-python-rtsp', examples_python,
      args : [check_example, '--frames', '30', '--', examples_python_script,
              '--source', 'videotestsrc num-buffers=300 horizontal-speed=2 ! video/x-raw,width=320,height=240'],
      depends : [gstdisstab],
      env : examples_env,
      timeout : 180,
      suite : 'examples')
    test('example-python-rtsp-errors', examples_python,
      args : [check_example, '--expect-error', 'invalid pipeline: .*method.*foo', '--',
              examples_python_script, '--props', 'method=foo'],
      depends : [gstdisstab],
      env : examples_env,
      timeout : 60,
      suite : 'examples')
    test('example-python-rtsp-missing-file', examples_python,
      args : [check_example, '--expect-error', 'ERROR from element filesrc',
              '--expect-error', 'No such file .*no-such-clip.avi', '--',
              examples_python_script, '--file', meson.current_build_dir() / 'no-such-clip.avi'],
      depends : [gstdisstab],
      env : examples_env,
      timeout : 60,
      suite : 'examples')
  else
    test('example-python-rtsp', examples_python,
      args : [check_example, '--skip', 'python3-gi, gir1.2-gstreamer-1.0 or gir1.2-gst-rtsp-server-1.0 missing'],
      suite : 'examples')
  endif
endif
