# The names GST_PLUGIN_DEFINE expects (PACKAGE is its "source" field).
gst_plugin_args = [
  '-DPACKAGE="@0@"'.format(meson.project_name()),
  '-DVERSION="@0@"'.format(meson.project_version()),
  '-DGST_PACKAGE_NAME="@0@"'.format(get_option('package-name')),
  '-DGST_PACKAGE_ORIGIN="@0@"'.format(get_option('package-origin')),
]

gstdisstab = library('gstdisstab',
  ['plugin.cpp', 'gstdisstab.cpp', 'gstdisstabenums.cpp',
   'gstdisstabformat.cpp', 'gstdisstabproperties.cpp'],
  cpp_args : gst_plugin_args,
  dependencies : [gst_dep, gstbase_dep, gstvideo_dep, disstab_core_dep],
  gnu_symbol_visibility : 'hidden',
  install : true,
  install_dir : plugins_install_dir)

# Where the element tests find the plugin (GST_PLUGIN_PATH_1_0).
gst_plugin_build_dir = meson.current_build_dir()

# The presets of GstPreset (live, balanced, steadiest): GStreamer reads an
# element type's presets from <its datadir>/gstreamer-1.0/presets, which is
# this directory under --prefix=/usr (the Debian package); GST_PRESET_PATH
# points elsewhere (the tests: the source tree).
install_data('presets/GstDisstab.prs',
  install_dir : get_option('datadir') / 'gstreamer-1.0' / 'presets')
gst_presets_src_dir = meson.current_source_dir() / 'presets'
