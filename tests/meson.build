subdir('core')
subdir('element')
subdir('pipeline')
if get_option('b_sanitize') == 'thread'
  subdir('tsan')
endif
