/* disstab: digital video stabilization for GStreamer
 *
 * This library is free software; you can redistribute it and/or
 * modify it under the terms of the GNU Lesser General Public
 * License as published by the Free Software Foundation; either
 * version 2.1 of the License, or (at your option) any later version.
 */
#include "gstdisstabenums.h"

#include "disstab/config.hpp"

/* The property table reads and writes the core kinds as these GEnums' ints
 * (gstdisstabproperties.cpp), so the numbers must never drift apart. */
static_assert ((int)GST_DISSTAB_METHOD_KMEANS ==
                   (int)disstab::MethodKind::KMeans,
    "GstDisstabMethod != MethodKind");
static_assert ((int)GST_DISSTAB_METHOD_BLOCK == (int)disstab::MethodKind::Block,
    "GstDisstabMethod != MethodKind");
static_assert ((int)GST_DISSTAB_METHOD_PHASE == (int)disstab::MethodKind::Phase,
    "GstDisstabMethod != MethodKind");
static_assert ((int)GST_DISSTAB_METHOD_HARRIS ==
                   (int)disstab::MethodKind::Harris,
    "GstDisstabMethod != MethodKind");
static_assert ((int)GST_DISSTAB_METHOD_ANISOTROPY ==
                   (int)disstab::MethodKind::Anisotropy,
    "GstDisstabMethod != MethodKind");
static_assert ((int)GST_DISSTAB_FLOW_FARNEBACK ==
                   (int)disstab::DenseFlowKind::Farneback,
    "GstDisstabFlow != DenseFlowKind");
static_assert ((int)GST_DISSTAB_FLOW_DIS == (int)disstab::DenseFlowKind::DIS,
    "GstDisstabFlow != DenseFlowKind");
static_assert ((int)GST_DISSTAB_FLOW_DIS_FINE ==
                   (int)disstab::DenseFlowKind::DISFine,
    "GstDisstabFlow != DenseFlowKind");
static_assert ((int)GST_DISSTAB_FLOW_DIS_SPARSE ==
                   (int)disstab::DenseFlowKind::DISSparse,
    "GstDisstabFlow != DenseFlowKind");
static_assert ((int)GST_DISSTAB_COMPENSATION_FRAME_TO_FRAME ==
                   (int)disstab::CompensationKind::FrameToFrame,
    "GstDisstabCompensation != CompensationKind");
static_assert ((int)GST_DISSTAB_COMPENSATION_REFERENCE ==
                   (int)disstab::CompensationKind::Reference,
    "GstDisstabCompensation != CompensationKind");
static_assert ((int)GST_DISSTAB_BORDER_BLACK == (int)disstab::BorderKind::Black,
    "GstDisstabBorder != BorderKind");
static_assert ((int)GST_DISSTAB_BORDER_REPLICATE ==
                   (int)disstab::BorderKind::Replicate,
    "GstDisstabBorder != BorderKind");
static_assert ((int)GST_DISSTAB_BORDER_REFLECT ==
                   (int)disstab::BorderKind::Reflect,
    "GstDisstabBorder != BorderKind");
static_assert ((int)GST_DISSTAB_BORDER_CROP == (int)disstab::BorderKind::Crop,
    "GstDisstabBorder != BorderKind");
static_assert ((int)GST_DISSTAB_BORDER_ADAPTIVE_ZOOM ==
                   (int)disstab::BorderKind::AdaptiveZoom,
    "GstDisstabBorder != BorderKind");
static_assert ((int)GST_DISSTAB_BORDER_FILL_PREVIOUS ==
                   (int)disstab::BorderKind::FillPrevious,
    "GstDisstabBorder != BorderKind");
static_assert ((int)GST_DISSTAB_MOTION_MODEL_TRANSLATION ==
                   (int)disstab::MotionModel::Translation,
    "GstDisstabMotionModel != MotionModel");
static_assert ((int)GST_DISSTAB_MOTION_MODEL_RIGID ==
                   (int)disstab::MotionModel::Rigid,
    "GstDisstabMotionModel != MotionModel");
static_assert ((int)GST_DISSTAB_MOTION_MODEL_SIMILARITY ==
                   (int)disstab::MotionModel::Similarity,
    "GstDisstabMotionModel != MotionModel");
static_assert ((int)GST_DISSTAB_TRANSFORM_INPUT_MODE_CORRECTION ==
                   (int)disstab::TransformInputMode::Correction,
    "GstDisstabTransformInputMode != TransformInputMode");
static_assert ((int)GST_DISSTAB_TRANSFORM_INPUT_MODE_RESMOOTH ==
                   (int)disstab::TransformInputMode::Resmooth,
    "GstDisstabTransformInputMode != TransformInputMode");
static_assert ((int)GST_DISSTAB_SMOOTHER_KALMAN ==
                   (int)disstab::SmootherKind::Kalman,
    "GstDisstabSmoother != SmootherKind");
static_assert ((int)GST_DISSTAB_SMOOTHER_NONE ==
                   (int)disstab::SmootherKind::None,
    "GstDisstabSmoother != SmootherKind");
static_assert ((int)GST_DISSTAB_SMOOTHER_MOVING_AVERAGE ==
                   (int)disstab::SmootherKind::MovingAverage,
    "GstDisstabSmoother != SmootherKind");
static_assert ((int)GST_DISSTAB_SMOOTHER_PLANNER ==
                   (int)disstab::SmootherKind::Planner,
    "GstDisstabSmoother != SmootherKind");

GType
gst_disstab_method_get_type (void)
{
  static const GEnumValue values[] = {
    { GST_DISSTAB_METHOD_KMEANS,
        "Dense optical flow (kmeans-flow), K-means dominant cluster (Rahmaniar "
        "2021)",
        "kmeans" },
    { GST_DISSTAB_METHOD_BLOCK,
        "16x16 block matching, MSE, search -15..15 (+-30 coarse to fine on a "
        "frame beyond it); median + robust rigid fit",
        "block" },
    { GST_DISSTAB_METHOD_PHASE,
        "Phase correlation of the frame and of 4x4 tiles; rigid fit", "phase" },
    { GST_DISSTAB_METHOD_HARRIS,
        "Harris corners tracked by SSD; robust similarity fit", "harris" },
    { GST_DISSTAB_METHOD_ANISOTROPY,
        "Gradient-anisotropy corners, 41x41 mutual matches, median + pivots",
        "anisotropy" },
    { 0, NULL, NULL },
  };
  /* C++11 guarantees thread-safe initialisation of function statics */
  static const GType type = g_enum_register_static ("GstDisstabMethod", values);

  return type;
}

GType
gst_disstab_smoother_get_type (void)
{
  static const GEnumValue values[] = {
    { GST_DISSTAB_SMOOTHER_KALMAN,
        "Constant-velocity Kalman filter; causal with lookahead=0, "
        "fixed-lag (RTS) smoother over lookahead frames otherwise",
        "kalman" },
    { GST_DISSTAB_SMOOTHER_NONE,
        "None: estimate and report only, frames pass unchanged", "none" },
    { GST_DISSTAB_SMOOTHER_MOVING_AVERAGE,
        "Centred moving average (boxcar) over 2*lookahead+1 frames; "
        "holds lookahead frames",
        "moving-average" },
    { GST_DISSTAB_SMOOTHER_PLANNER,
        "Path planned inside crop-budget (default): a virtual gimbal with "
        "lookahead 0-9, re-planned every frame over the next lookahead "
        "frames from 10, the whole file with transform-input-mode=resmooth",
        "planner" },
    { 0, NULL, NULL },
  };
  static const GType type =
      g_enum_register_static ("GstDisstabSmoother", values);

  return type;
}

GType
gst_disstab_compensation_get_type (void)
{
  static const GEnumValue values[] = {
    { GST_DISSTAB_COMPENSATION_FRAME_TO_FRAME,
        "Accumulate the motion between consecutive frames", "frame-to-frame" },
    { GST_DISSTAB_COMPENSATION_REFERENCE,
        "Estimate against a reference frame, re-anchored when it is lost",
        "reference" },
    { 0, NULL, NULL },
  };
  static const GType type =
      g_enum_register_static ("GstDisstabCompensation", values);

  return type;
}

GType
gst_disstab_flow_get_type (void)
{
  static const GEnumValue values[] = {
    { GST_DISSTAB_FLOW_FARNEBACK,
        "Farneback dense optical flow (Rahmaniar 2021)", "farneback" },
    { GST_DISSTAB_FLOW_DIS,
        "DIS optical flow, ultrafast preset: the cheapest, less accurate",
        "dis" },
    { GST_DISSTAB_FLOW_DIS_FINE,
        "DIS optical flow down to pyramid level 1: as accurate as Farneback "
        "and cheaper (docs/performance.md)",
        "dis-fine" },
    { GST_DISSTAB_FLOW_DIS_SPARSE,
        "dis-fine's flow computed only where it is sampled (default): the "
        "same flow, bit for bit, for a fifth fewer instructions per frame "
        "(docs/performance.md)",
        "dis-sparse" },
    { 0, NULL, NULL },
  };
  static const GType type = g_enum_register_static ("GstDisstabFlow", values);

  return type;
}

GType
gst_disstab_border_get_type (void)
{
  static const GEnumValue values[] = {
    { GST_DISSTAB_BORDER_BLACK, "Black where the frame has no source",
        "black" },
    { GST_DISSTAB_BORDER_REPLICATE, "Repeat the nearest edge pixel",
        "replicate" },
    { GST_DISSTAB_BORDER_REFLECT, "Mirror the frame about its edge pixels",
        "reflect" },
    { GST_DISSTAB_BORDER_CROP,
        "Fixed zoom about the centre that hides the borders (zoom-percent, "
        "0: measured)",
        "crop" },
    { GST_DISSTAB_BORDER_ADAPTIVE_ZOOM,
        "Zoom following the needed correction, at most zoom-speed % a frame",
        "adaptive-zoom" },
    { GST_DISSTAB_BORDER_FILL_PREVIOUS,
        "Fill from the previous output frame (mosaic)", "fill-previous" },
    { 0, NULL, NULL },
  };
  static const GType type = g_enum_register_static ("GstDisstabBorder", values);

  return type;
}

GType
gst_disstab_motion_model_get_type (void)
{
  static const GEnumValue values[] = {
    { GST_DISSTAB_MOTION_MODEL_TRANSLATION,
        "Translation only (the rotation is estimated and dropped, so it cannot "
        "leak into the translation)",
        "translation" },
    { GST_DISSTAB_MOTION_MODEL_RIGID, "Rotation and translation", "rigid" },
    { GST_DISSTAB_MOTION_MODEL_SIMILARITY,
        "Rotation, translation and zoom (harris; rigid for the other methods)",
        "similarity" },
    { 0, NULL, NULL },
  };
  static const GType type =
      g_enum_register_static ("GstDisstabMotionModel", values);

  return type;
}

GType
gst_disstab_transform_input_mode_get_type (void)
{
  static const GEnumValue values[] = {
    { GST_DISSTAB_TRANSFORM_INPUT_MODE_CORRECTION,
        "Apply the file's corrections as they are", "correction" },
    { GST_DISSTAB_TRANSFORM_INPUT_MODE_RESMOOTH,
        "Smooth the file's raw camera path with the element's smoother",
        "resmooth" },
    { 0, NULL, NULL },
  };
  static const GType type =
      g_enum_register_static ("GstDisstabTransformInputMode", values);

  return type;
}
