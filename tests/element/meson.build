# Element tests: gst-check + GstHarness, frames from the core's synthetic
# scene. The plugin comes from the build tree; the registry is private to
# the test so an installed disstab (or a stale cache) cannot interfere.
if not gstcheck_dep.found()
  subdir_done()
endif

# test_properties_documented checks docs/element.md against the element.
test_disstab = executable('test_disstab', 'test_disstab.cpp',
  cpp_args : ['-DDISSTAB_ELEMENT_DOC="@0@"'.format(
    meson.project_source_root() / 'docs' / 'element.md'),
    '-DDISSTAB_PACKAGE_NAME="@0@"'.format(get_option('package-name')),
    '-DDISSTAB_PACKAGE_ORIGIN="@0@"'.format(get_option('package-origin'))],
  dependencies : [gstcheck_dep, gst_dep, gstbase_dep, gstvideo_dep, disstab_core_dep])

element_env = environment()
element_env.set('GST_PLUGIN_PATH_1_0', gst_plugin_build_dir)
# The system plugins stay visible (set explicitly, never blanked), for tests
# that want videotestsrc and friends.
element_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', gst_dep.get_variable('pluginsdir'))
element_env.set('GST_REGISTRY', meson.current_build_dir() / 'registry.bin')
element_env.set('CK_DEFAULT_TIMEOUT', '120')
# The presets from the source tree, not an installed copy.
element_env.set('GST_PRESET_PATH', gst_presets_src_dir)

test('element-disstab', test_disstab,
  depends : gstdisstab,
  env : element_env,
  suite : 'element',
  timeout : 300)

# The plugin loads and describes itself the way users will see it.
gst_inspect = find_program('gst-inspect-1.0', required : false)
if gst_inspect.found()
  test('element-inspect', gst_inspect,
    args : ['disstab'],
    depends : gstdisstab,
    env : element_env,
    suite : 'element')
endif

# Reliability tests (docs/reliability.md): lifecycle, bad input, gaps and
# QoS, properties under load, errors. One executable each, sharing
# element_harness.hpp.
reliability_tests = {
  'lifecycle' : 'test_lifecycle.cpp',
  'gaps' : 'test_gaps.cpp',
  'bad-input' : 'test_bad_input.cpp',
  'errors' : 'test_errors.cpp',
  'properties-stress' : 'test_properties_stress.cpp',
}
foreach name, source : reliability_tests
  exe = executable('test_' + name.underscorify(), source,
    dependencies : [gstcheck_dep, gst_dep, gstbase_dep, gstvideo_dep, disstab_core_dep])
  test('element-' + name, exe,
    depends : gstdisstab,
    env : element_env,
    suite : 'element',
    timeout : 300)
endforeach

# Issue 6 (docs/element.md: border, motion-model, tripod, transform-file,
# the affine meta): each mode checked on the pixels and messages it gives.
issue6_tests = ['border', 'tripod', 'transform_file', 'meta']
foreach name : issue6_tests
  exe = executable('test_' + name, 'test_' + name + '.cpp',
    dependencies : [gstcheck_dep, gst_dep, gstbase_dep, gstvideo_dep, disstab_core_dep])
  test('element-' + name.underscorify(), exe,
    depends : gstdisstab,
    env : element_env,
    suite : 'element',
    timeout : 300)
endforeach

# Issue 7: the threads property does not change the output.
test_threads = executable('test_threads', 'test_threads.cpp',
  dependencies : [gstcheck_dep, gst_dep, gstbase_dep, gstvideo_dep, disstab_core_dep])
test('element-threads', test_threads,
  depends : gstdisstab,
  env : element_env,
  suite : 'element',
  timeout : 300)

# Issue 15: every format of the template through appsrc ! disstab ! appsink,
# pixel-checked in every plane at its own depth.
gstapp_dep = dependency('gstreamer-app-1.0', required : false)
if gstapp_dep.found()
  test_formats = executable('test_formats', 'test_formats.cpp',
    dependencies : [gstcheck_dep, gst_dep, gstbase_dep, gstvideo_dep, gstapp_dep, opencv_dep])
  test('element-formats', test_formats,
    depends : gstdisstab,
    env : element_env,
    suite : 'element',
    timeout : 300)
endif

# Issue 15: GstPreset and the shipped presets.
test_presets = executable('test_presets', 'test_presets.cpp',
  cpp_args : ['-DDISSTAB_PRESETS_FILE="@0@"'.format(gst_presets_src_dir / 'GstDisstab.prs')],
  dependencies : [gstcheck_dep, gst_dep])
test('element-presets', test_presets,
  depends : gstdisstab,
  env : element_env,
  suite : 'element')

# Issue 12: the hard scenes of tests/core/hard_scene_frames.hpp through the element.
test_hard_scenes_element = executable('test_hard_scenes_element', 'test_hard_scenes.cpp',
  include_directories : include_directories('../core'),
  dependencies : [gstcheck_dep, gst_dep, gstbase_dep, gstvideo_dep, disstab_core_dep])
test('element-hard_scenes', test_hard_scenes_element,
  depends : gstdisstab,
  env : element_env,
  suite : 'element',
  timeout : 300)
