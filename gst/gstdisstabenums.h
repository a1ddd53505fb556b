/* disstab: digital video stabilization for GStreamer
 *
 * This library is free software; you can redistribute it and/or
 * modify it under the terms of the GNU Lesser General Public
 * License as published by the Free Software Foundation; either
 * version 2.1 of the License, or (at your option) any later version.
 */
#ifndef __GST_DISSTAB_ENUMS_H__
#define __GST_DISSTAB_ENUMS_H__

#include <glib-object.h>

G_BEGIN_DECLS

/**
 * GstDisstabMethod:
 * @GST_DISSTAB_METHOD_KMEANS: dense optical flow (kmeans-flow: DIS fine by
 *   default, the paper's Farneback selectable); the camera motion is the
 *   rigid fit of the dominant K-means cluster of the flow vectors
 *   (Rahmaniar 2021).
 * @GST_DISSTAB_METHOD_BLOCK: 16x16 block matching (MSE, search -15..15),
 *   coarse to fine; median translation refined by a robust rigid fit.
 * @GST_DISSTAB_METHOD_PHASE: phase correlation of the frame and of 4x4
 *   tiles; rigid fit on the tile shifts.
 * @GST_DISSTAB_METHOD_HARRIS: Harris corners tracked by SSD, robust
 *   similarity fit.
 * @GST_DISSTAB_METHOD_ANISOTROPY: corners where the gradient has no
 *   dominant direction, 41x41 mutual matches, median translation and the
 *   best of 5 rotation pivots.
 *
 * How the inter-frame camera motion is estimated. Numerically identical to
 * disstab::MethodKind.
 */
typedef enum {
  GST_DISSTAB_METHOD_KMEANS = 0,
  GST_DISSTAB_METHOD_BLOCK = 1,
  GST_DISSTAB_METHOD_PHASE = 2,
  GST_DISSTAB_METHOD_HARRIS = 3,
  GST_DISSTAB_METHOD_ANISOTROPY = 4,
} GstDisstabMethod;

/**
 * GstDisstabSmoother:
 * @GST_DISSTAB_SMOOTHER_KALMAN: constant-velocity Kalman filter on the camera
 *   path: causal (no latency) with #GstDisstab:lookahead 0, a fixed-lag
 *   (Rauch-Tung-Striebel) smoother over the next lookahead frames otherwise.
 * @GST_DISSTAB_SMOOTHER_NONE: no smoothing: the motion is estimated and
 *   reported, frames pass unchanged.
 * @GST_DISSTAB_SMOOTHER_MOVING_AVERAGE: centred moving average (boxcar) of
 *   the camera path over 2 * lookahead + 1 frames; holds lookahead frames,
 *   at least 1 (the 3-frame boxcar).
 * @GST_DISSTAB_SMOOTHER_PLANNER: the output path planned as an optimisation
 *   inside #GstDisstab:crop-budget, re-planned every frame over the last 30
 *   frames and the next lookahead frames; with transform-input-mode=resmooth
 *   over the recorded path, with no latency.
 *
 * How the intended camera path is derived from the measured one.
 * Numerically identical to disstab::SmootherKind.
 */
typedef enum {
  GST_DISSTAB_SMOOTHER_KALMAN = 0,
  GST_DISSTAB_SMOOTHER_NONE = 1,
  GST_DISSTAB_SMOOTHER_MOVING_AVERAGE = 2,
  GST_DISSTAB_SMOOTHER_PLANNER = 3,
} GstDisstabSmoother;

/**
 * GstDisstabCompensation:
 * @GST_DISSTAB_COMPENSATION_FRAME_TO_FRAME: accumulate the motion between
 *   consecutive frames.
 * @GST_DISSTAB_COMPENSATION_REFERENCE: estimate every frame against a
 *   reference frame, so errors do not accumulate; a new reference is taken
 *   when the view moves too far from it or the estimate gets weak.
 *
 * How the camera path is measured. Numerically identical to
 * disstab::CompensationKind.
 */
typedef enum {
  GST_DISSTAB_COMPENSATION_FRAME_TO_FRAME = 0,
  GST_DISSTAB_COMPENSATION_REFERENCE = 1,
} GstDisstabCompensation;

/**
 * GstDisstabFlow:
 * @GST_DISSTAB_FLOW_FARNEBACK: Farneback dense optical flow, as in
 *   Rahmaniar (2021).
 * @GST_DISSTAB_FLOW_DIS: DIS optical flow (Kroeger et al. 2016, ultrafast
 *   preset): several times cheaper; with the Lucas-Kanade refinement of
 *   the camera cluster it is as accurate (docs/accuracy.md), except with
 *   an object over a third of the frame.
 * @GST_DISSTAB_FLOW_DIS_FINE: DIS down to pyramid level 1: as accurate as
 *   Farneback, also with a large moving object, about 3x faster.
 * @GST_DISSTAB_FLOW_DIS_SPARSE: the default: dis-fine's flow computed only
 *   where it is sampled (no dense field), the same flow bit for bit, a
 *   fifth fewer instructions per frame (docs/performance.md).
 *
 * The dense flow behind method=kmeans. Numerically identical to
 * disstab::DenseFlowKind.
 */
typedef enum {
  GST_DISSTAB_FLOW_FARNEBACK = 0,
  GST_DISSTAB_FLOW_DIS = 1,
  GST_DISSTAB_FLOW_DIS_FINE = 2,
  GST_DISSTAB_FLOW_DIS_SPARSE = 3,
} GstDisstabFlow;

#define GST_TYPE_DISSTAB_FLOW (gst_disstab_flow_get_type ())
GType gst_disstab_flow_get_type (void);

/**
 * GstDisstabBorder:
 * @GST_DISSTAB_BORDER_BLACK: uncovered pixels are black.
 * @GST_DISSTAB_BORDER_REPLICATE: uncovered pixels repeat the nearest edge
 *   pixel of the frame.
 * @GST_DISSTAB_BORDER_REFLECT: uncovered pixels mirror the frame about its
 *   edge pixels.
 * @GST_DISSTAB_BORDER_CROP: the corrected frame is magnified about its
 *   centre by a fixed zoom (#GstDisstab:zoom-percent, or measured over the
 *   first second when 0) that hides the borders.
 * @GST_DISSTAB_BORDER_ADAPTIVE_ZOOM: the zoom follows the correction the
 *   frames need, changing by at most #GstDisstab:zoom-speed percent a
 *   frame.
 * @GST_DISSTAB_BORDER_FILL_PREVIOUS: uncovered pixels come from the
 *   previous output frame (a mosaic).
 *
 * What the output shows where the corrected frame has no source pixel.
 * Numerically identical to disstab::BorderKind.
 */
typedef enum {
  GST_DISSTAB_BORDER_BLACK = 0,
  GST_DISSTAB_BORDER_REPLICATE = 1,
  GST_DISSTAB_BORDER_REFLECT = 2,
  GST_DISSTAB_BORDER_CROP = 3,
  GST_DISSTAB_BORDER_ADAPTIVE_ZOOM = 4,
  GST_DISSTAB_BORDER_FILL_PREVIOUS = 5,
} GstDisstabBorder;

/**
 * GstDisstabMotionModel:
 * @GST_DISSTAB_MOTION_MODEL_TRANSLATION: translation only; every method's
 *   fits leave the rotation out (the angle is exactly 0).
 * @GST_DISSTAB_MOTION_MODEL_RIGID: rotation and translation.
 * @GST_DISSTAB_MOTION_MODEL_SIMILARITY: rotation, translation and zoom,
 *   where the method fits a zoom (harris); rigid for the others.
 *
 * Which camera motion is estimated and corrected. Numerically identical to
 * disstab::MotionModel.
 */
typedef enum {
  GST_DISSTAB_MOTION_MODEL_TRANSLATION = 0,
  GST_DISSTAB_MOTION_MODEL_RIGID = 1,
  GST_DISSTAB_MOTION_MODEL_SIMILARITY = 2,
} GstDisstabMotionModel;

/**
 * GstDisstabTransformInputMode:
 * @GST_DISSTAB_TRANSFORM_INPUT_MODE_CORRECTION: apply the file's
 *   corrections (and zoom) as they are.
 * @GST_DISSTAB_TRANSFORM_INPUT_MODE_RESMOOTH: take the file's raw camera
 *   path and smooth it with #GstDisstab:smoother.
 *
 * What #GstDisstab:transform-input takes from the file. Numerically
 * identical to disstab::TransformInputMode.
 */
typedef enum {
  GST_DISSTAB_TRANSFORM_INPUT_MODE_CORRECTION = 0,
  GST_DISSTAB_TRANSFORM_INPUT_MODE_RESMOOTH = 1,
} GstDisstabTransformInputMode;

#define GST_TYPE_DISSTAB_BORDER (gst_disstab_border_get_type ())
GType gst_disstab_border_get_type (void);

#define GST_TYPE_DISSTAB_MOTION_MODEL (gst_disstab_motion_model_get_type ())
GType gst_disstab_motion_model_get_type (void);

#define GST_TYPE_DISSTAB_TRANSFORM_INPUT_MODE                                  \
  (gst_disstab_transform_input_mode_get_type ())
GType gst_disstab_transform_input_mode_get_type (void);

#define GST_TYPE_DISSTAB_COMPENSATION (gst_disstab_compensation_get_type ())
GType gst_disstab_compensation_get_type (void);

#define GST_TYPE_DISSTAB_METHOD (gst_disstab_method_get_type ())
GType gst_disstab_method_get_type (void);

#define GST_TYPE_DISSTAB_SMOOTHER (gst_disstab_smoother_get_type ())
GType gst_disstab_smoother_get_type (void);

G_END_DECLS

#endif /* __GST_DISSTAB_ENUMS_H__ */
