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
