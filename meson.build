project('disstab', ['c', 'cpp'],
  version : '0.1.0',
  license : 'LGPL-2.1-or-later',
  meson_version : '>= 1.0',
  default_options : ['cpp_std=c++17', 'buildtype=release', 'warning_level=2',
                     'b_ndebug=if-release'])

gst_req = '>= 1.22'
gst_dep = dependency('gstreamer-1.0', version : gst_req)
gstbase_dep = dependency('gstreamer-base-1.0', version : gst_req)
gstvideo_dep = dependency('gstreamer-video-1.0', version : gst_req)
gstcheck_dep = dependency('gstreamer-check-1.0', version : gst_req, required : get_option('tests'))
opencv_dep = dependency('opencv4', version : '>= 4.2')
eigen_dep = dependency('eigen3', version : '>= 3.3')

plugins_install_dir = get_option('libdir') / 'gstreamer-1.0'

# OpenCV's headers trip -Wdeprecated-enum-enum-conversion and friends.
add_project_arguments('-Wno-deprecated-enum-enum-conversion', language : 'cpp')
# The sparse DIS flow's 8-lane helpers take 32-byte vectors by value; they
# are always inlined, so GCC's note that such parameters changed ABI in GCC
# 4.6 is about a call that never happens.
add_project_arguments(meson.get_compiler('cpp').get_supported_arguments('-Wno-psabi'),
  language : 'cpp')

# -Dfuzz=true (scripts/fuzz.sh): every target instrumented for libFuzzer,
# ASan and UBSan; the harnesses in tests/fuzz link the fuzzer's main.
if get_option('fuzz')
  if meson.get_compiler('cpp').get_id() != 'clang'
    error('-Dfuzz=true needs clang: CXX=clang++ CC=clang meson setup build-fuzz -Dfuzz=true -Db_lundef=false')
  endif
  fuzz_flags = ['-fsanitize=fuzzer-no-link,address,undefined', '-fno-sanitize-recover=undefined',
                '-fno-omit-frame-pointer']
  add_project_arguments(fuzz_flags, language : ['c', 'cpp'])
  add_project_link_arguments('-fsanitize=address,undefined', language : ['c', 'cpp'])
endif

subdir('src')
subdir('gst')
subdir('tools')
if get_option('tests').allowed()
  subdir('tests')
endif
subdir('bench')
subdir('examples')
if get_option('fuzz')
  subdir('tests/fuzz')
endif
