core_sources = files(
  'rigid_transform.cpp',
  'config.cpp',
  'recommended_config.cpp',
  'factory.cpp',
  'trust/border_probe.cpp',
  'trust/motion_trust.cpp',
  'trust/correction_easing.cpp',
  'trust/border_and_consistency_check.cpp',
  'stabilizer.cpp',
  'frame/luma_source.cpp',
  'frame/noise_level.cpp',
  'estimators/rigid_fit.cpp',
  'estimators/gap_statistic.cpp',
  'estimators/kmeans_2d.cpp',
  'estimators/kmeans_flow_estimator.cpp',
  'flow/sparse_dis_flow.cpp',
  'estimators/block_matching_estimator.cpp',
  'estimators/phase_correlation_estimator.cpp',
  'estimators/harris_estimator.cpp',
  'estimators/anisotropy_estimator.cpp',
  'estimators/patch_match.cpp',
  'estimators/corner_detection.cpp',
  'smoothing/kalman_smoother.cpp',
  'smoothing/passthrough_smoother.cpp',
  'smoothing/moving_average_smoother.cpp',
  'plan/budget_clamp.cpp',
  'plan/causal_gimbal.cpp',
  'plan/constrained_planner.cpp',
  'plan/crop_budget.cpp',
  'plan/fast_move.cpp',
  'plan/window_plan.cpp',
  'plan/path_qp.cpp',
  'warp/affine_compensator.cpp',
  'warp/correction_limits.cpp',
  'correction/correction_policy.cpp',
  'camera_path/camera_paths.cpp',
  'plan/smoothed_plan.cpp',
  'warp/zoom_policy.cpp',
  'warp/frame_renderer.cpp',
  'warp/normalised_matrix.cpp',
  'io/transform_log.cpp',
  'synthetic/synthetic_scene.cpp',
  'synthetic/shake_presets.cpp',
  'util/parallel_for.cpp',
  'util/spectral_lowpass.cpp',
  'util/split_complex_dft.cpp',
  'util/worker_pool.cpp',
)

core_inc = include_directories('.')

disstab_core = static_library('disstab-core', core_sources,
  include_directories : core_inc,
  dependencies : [opencv_dep, eigen_dep, dependency('threads')],
  pic : true,
  gnu_symbol_visibility : 'hidden')

disstab_core_dep = declare_dependency(link_with : disstab_core,
  include_directories : core_inc,
  dependencies : [opencv_dep, eigen_dep, dependency('threads')])

# disstab-metrics: stabilization quality metrics over any output video
# (tools/disstab-metrics, docs/metrics.md). Not part of the element.
metrics_sources = files(
  'metrics/path.cpp',
  'metrics/image.cpp',
  'metrics/features.cpp',
  'metrics/truth.cpp',
  'metrics/plan_score.cpp',
  'metrics/analyser.cpp',
  'metrics/report.cpp',
  'metrics/video.cpp',
)

disstab_metrics = static_library('disstab-metrics', metrics_sources,
  include_directories : core_inc,
  dependencies : [opencv_dep])

disstab_metrics_dep = declare_dependency(link_with : disstab_metrics,
  include_directories : core_inc,
  dependencies : [opencv_dep])
