gtest_dep = dependency('gtest', main : true, required : get_option('tests'))

# src/estimators: tests/core/estimators.
subdir('estimators')

core_tests = [
  'rigid_transform',
  'compensator',
  'kalman_smoother',
  'moving_average_smoother',
  'path_qp',
  'crop_budget',
  'constrained_planner',
  'stabilizer',
  'hard_scenes',
]

foreach name : core_tests
  exe = executable('test_' + name, 'test_' + name + '.cpp',
    dependencies : [disstab_core_dep, gtest_dep])
  test('core-' + name, exe, suite : 'core', timeout : 300)
endforeach

# disstab-metrics (src/metrics): known answers on synthetic clips.
test_metrics = executable('test_metrics', 'test_metrics.cpp',
  dependencies : [disstab_metrics_dep, disstab_core_dep, gtest_dep])
test('core-metrics', test_metrics, suite : 'core', timeout : 300)

# Issue 6: border policy, zoom, motion models, transform file.
foreach name : ['zoom_policy', 'frame_renderer', 'motion_model', 'transform_log']
  exe = executable('test_' + name, 'test_' + name + '.cpp',
    dependencies : [disstab_core_dep, gtest_dep])
  test('core-' + name, exe, suite : 'core', timeout : 300)
endforeach

# Issue 11: the true-path measures and Gaussian references of
# bench/smoother-tradeoff.
test_plan_score = executable('test_plan_score', 'test_plan_score.cpp',
  include_directories : include_directories('../../bench/reference'),
  dependencies : [disstab_metrics_dep, disstab_core_dep, gtest_dep])
test('core-plan_score', test_plan_score, suite : 'core', timeout : 60)

# Tests laid out like src/: tests/core/<folder>/test_<name>.cpp tests
# src/<folder>/<name>.
foreach path : ['util/test_parallel', 'test_factory', 'test_config', 'stabilizer/test_queue',
                'correction/test_correction_policy', 'plan/test_plans', 'frame/test_noise_level',
                'trust/test_border_probe', 'util/test_split_complex_dft']
  exe = executable(path.replace('/', '_'), path + '.cpp',
    dependencies : [disstab_core_dep, gtest_dep])
  test('core-' + path.replace('test_', '').replace('/', '-'), exe, suite : 'core', timeout : 300)
endforeach
