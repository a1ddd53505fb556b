# Tests of src/estimators, laid out like it. Suite core.

# One file per source of src/estimators, and the method-specific tests of
# each estimator.
foreach name : ['rigid_fit', 'patch_match', 'corner_detection', 'gap_statistic', 'kmeans_2d',
                'kmeans_flow_estimator', 'block_matching_estimator',
                'phase_correlation_estimator', 'harris_estimator', 'anisotropy_estimator',
                'sparse_dis_flow']
  exe = executable('test_' + name, 'test_' + name + '.cpp',
    dependencies : [disstab_core_dep, gtest_dep])
  test('core-' + name, exe, suite : 'core', timeout : 300)
endforeach

# The parameterized suite every estimator shares (test_estimators.cpp), one
# meson test per method so that they run in parallel.
test_estimators = executable('test_estimators', 'test_estimators.cpp',
  dependencies : [disstab_core_dep, gtest_dep])
foreach method : ['KMeans', 'KMeansDisFine', 'KMeansDisSparse', 'Block', 'Phase', 'Harris', 'Anisotropy']
  test('core-estimators-' + method.to_lower(), test_estimators,
    args : ['--gtest_filter=' + method + '/*'], suite : 'core', timeout : 300)
endforeach
