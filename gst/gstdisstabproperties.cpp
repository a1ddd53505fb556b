/* disstab: digital video stabilization for GStreamer
 *
 * This library is free software; you can redistribute it and/or
 * modify it under the terms of the GNU Lesser General Public
 * License as published by the Free Software Foundation; either
 * version 2.1 of the License, or (at your option) any later version.
 */

/* Every property of the element, declared once: one row of kProperties
 * gives its name, nick, blurb, range, flags and the field it lives in.
 * The type comes from that field of the core's disstab::StabilizerConfig
 * (src/disstab/config.hpp) and the default from disstab::recommended_config
 * (src/disstab/recommended_config.hpp), so they cannot drift from the core. Adding a property is adding a row. The blurb is one
 * sentence for gst-inspect-1.0; what the property does in detail, and when
 * a change takes effect, goes in the table of docs/element.md (a test
 * compares the two). */

#include "gstdisstabproperties.h"

#include <cstring>
#include <string>
#include <type_traits>

#include "gstdisstabenums.h"

namespace {

/* *INDENT-OFF* */
enum class ValueKind { Boolean, Uint, Double, Enum, String };

/* A typed reference to the field a property lives in. */
struct FieldRef
{
  ValueKind kind;
  void *field;
  bool reconfigures; /* a change must reach the core */
};

FieldRef
ref (bool &v, bool core)
{
  return { ValueKind::Boolean, &v, core };
}
/* the config's counts (frames, threads) are never negative */
FieldRef
ref (int &v, bool core)
{
  return { ValueKind::Uint, &v, core };
}
FieldRef
ref (double &v, bool core)
{
  return { ValueKind::Double, &v, core };
}
FieldRef
ref (std::string &v, bool core)
{
  return { ValueKind::String, &v, core };
}
template <typename E, typename = std::enable_if_t<std::is_enum_v<E> > >
FieldRef
ref (E &v, bool core)
{
  /* read and written as the int of the element's GEnum, which
     * gstdisstabenums.cpp checks value by value */
  static_assert (std::is_same_v<std::underlying_type_t<E>, int>);
  return { ValueKind::Enum, &v, core };
}
/* *INDENT-ON* */

/* A property that is another one's view of a field (rotation). */
struct Alias
{
  GType type;
  void (*get) (const GstDisstabSettings &s, GValue *value);
  /* TRUE: the settings changed */
  bool (*set) (GstDisstabSettings &s, const GValue *value);
};

struct PropertyRow
{
  const char *name;
  const char *nick;
  const char *blurb;
  /* where the value lives; NULL for an alias */
  FieldRef (*field) (GstDisstabSettings &s);
  GType (*enum_type) (void); /* enum fields: the element's GEnum */
  double minimum, maximum;   /* numbers */
  GParamFlags flags;
  const Alias *alias;
};

/* In the core's configuration: a change reconfigures the core at the next
 * frame. In the element only: read by the element itself. */
#define CONFIG(member)                                                         \
  [] (GstDisstabSettings &s) { return ref (s.config.member, true); }
#define ELEMENT(member)                                                        \
  [] (GstDisstabSettings &s) { return ref (s.member, false); }

const GParamFlags PLAYING =
    (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                  GST_PARAM_MUTABLE_PLAYING);
/* numbers a controller may drive (gst_object_sync_values per frame) */
const GParamFlags TUNING = (GParamFlags)(PLAYING | GST_PARAM_CONTROLLABLE);
/* files are opened when the element starts */
const GParamFlags READY =
    (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                  GST_PARAM_MUTABLE_READY);

/* rotation: false is motion-model=translation; true leaves rigid and
   * similarity alone and turns translation into rigid */
const Alias kRotation = {
  G_TYPE_BOOLEAN,
  [] (const GstDisstabSettings &s, GValue *value) {
    g_value_set_boolean (value,
        s.config.motion_model != disstab::MotionModel::Translation);
  },
  [] (GstDisstabSettings &s, const GValue *value) {
    disstab::MotionModel &model = s.config.motion_model;
    const disstab::MotionModel before = model;

    if (!g_value_get_boolean (value))
      model = disstab::MotionModel::Translation;
    else if (model == disstab::MotionModel::Translation)
      model = disstab::MotionModel::Rigid;
    return model != before;
  },
};

/* *INDENT-OFF* */
const PropertyRow kProperties[] = {
  { "method", "Method",
      "How the camera motion between consecutive frames is estimated",
      CONFIG (method), gst_disstab_method_get_type, 0, 0, PLAYING, nullptr },
  { "smoother", "Smoother",
      "How the intended camera path is derived from the measured one "
      "(none: estimate and report only, frames pass unchanged)",
      CONFIG (smoother), gst_disstab_smoother_get_type, 0, 0, PLAYING,
      nullptr },
  { "lookahead", "Look-ahead",
      "Frames held back so that the smoother can see ahead, reported as "
      "latency",
      CONFIG (lookahead_frames), nullptr, 0, 120, PLAYING, nullptr },
  { "analysis-scale", "Analysis scale",
      "Scale of the frames the motion is estimated on, relative to the "
      "input (smaller is faster and coarser)",
      CONFIG (analysis_scale), nullptr, 0.05, 1.0, PLAYING, nullptr },
  { "kalman-process-noise", "Kalman process noise",
      "Kalman smoother: variance of the random acceleration of the intended "
      "camera path, in (px/frame^2)^2 (larger follows the camera closer)",
      CONFIG (kalman.process_noise), nullptr, 1e-9, 1e6, TUNING, nullptr },
  { "kalman-measurement-noise", "Kalman measurement noise",
      "Kalman smoother: variance of the shake around the intended camera "
      "path, in px^2 (larger smooths more)",
      CONFIG (kalman.measurement_noise), nullptr, 1e-9, 1e6, TUNING, nullptr },
  { "post-messages", "Post messages",
      "Post a 'disstab' element message with the motion, the camera path "
      "and the correction of every output frame",
      ELEMENT (post_messages), nullptr, 0, 0, PLAYING, nullptr },
  { "compensation", "Compensation",
      "How the camera path is measured: from frame to frame, or against a "
      "reference frame that is replaced when the view leaves it",
      CONFIG (compensation), gst_disstab_compensation_get_type, 0, 0, PLAYING,
      nullptr },
  { "max-shift-x", "Maximum horizontal shift",
      "Largest horizontal correction of a frame, in pixels (-1: no limit)",
      CONFIG (limits.max_shift_x_px), nullptr, -1.0, 1e5, TUNING, nullptr },
  { "max-shift-y", "Maximum vertical shift",
      "Largest vertical correction of a frame, in pixels (-1: no limit)",
      CONFIG (limits.max_shift_y_px), nullptr, -1.0, 1e5, TUNING, nullptr },
  { "kmeans-flow", "K-means dense flow",
      "The dense optical flow that method=kmeans clusters",
      CONFIG (kmeans.flow), gst_disstab_flow_get_type, 0, 0, PLAYING, nullptr },
  { "max-angle", "Maximum rotation",
      "Largest rotation correction of a frame, in degrees (-1: no limit)",
      CONFIG (limits.max_angle_deg), nullptr, -1.0, 180.0, TUNING, nullptr },
  { "border", "Border",
      "What the output shows where the corrected frame has no source pixel",
      CONFIG (border.kind), gst_disstab_border_get_type, 0, 0, PLAYING,
      nullptr },
  { "crop-budget", "Crop budget",
      "Fraction of the frame the correction may crop, honoured by every "
      "smoother; border=crop zooms by 1/(1 - crop-budget) (0: no bound)",
      CONFIG (border.crop_budget), nullptr, 0.0, 0.5, PLAYING, nullptr },
  { "zoom-percent", "Zoom percent",
      "border=crop: the zoom in percent (0: the crop budget's, or measured "
      "without a budget); border=adaptive-zoom: the largest zoom (0: 50)",
      CONFIG (border.zoom_percent), nullptr, 0.0, 50.0, PLAYING, nullptr },
  { "zoom-speed", "Zoom speed",
      "border=adaptive-zoom: the largest change of the zoom per frame, in "
      "percent",
      CONFIG (border.zoom_speed_percent), nullptr, 0.01, 5.0, TUNING, nullptr },
  { "motion-model", "Motion model",
      "Which camera motion is estimated and corrected (similarity adds the "
      "zoom where the method fits one)",
      CONFIG (motion_model), gst_disstab_motion_model_get_type, 0, 0, PLAYING,
      nullptr },
  { "rotation", "Rotation",
      "Alias of motion-model: false is translation, true turns translation "
      "into rigid",
      nullptr, nullptr, 0, 0, PLAYING, &kRotation },
  { "tripod", "Tripod",
      "Lock the view to a reference frame, taking a new one only when the "
      "view is lost",
      CONFIG (tripod), nullptr, 0, 0, PLAYING, nullptr },
  { "transform-file", "Transform file",
      "CSV file to write the motion, camera path and correction of every "
      "output frame to (set in NULL or READY)",
      CONFIG (transform_output), nullptr, 0, 0, READY, nullptr },
  { "transform-input", "Transform input",
      "Transform file to apply instead of estimating the motion (set in "
      "NULL or READY)",
      CONFIG (transform_input), nullptr, 0, 0, READY, nullptr },
  { "transform-input-mode", "Transform input mode",
      "What transform-input applies: the file's corrections, or its camera "
      "path smoothed again (set in NULL or READY)",
      CONFIG (transform_input_mode), gst_disstab_transform_input_mode_get_type,
      0, 0, READY, nullptr },
  { "threads", "Threads",
      "Threads for the estimation and the warp of each frame (0: all cores); "
      "the output does not depend on it",
      CONFIG (threads), nullptr, 0, 64, PLAYING, nullptr },
};
/* *INDENT-ON* */

#undef CONFIG
#undef ELEMENT

const guint kNumProperties = G_N_ELEMENTS (kProperties);

GType
value_type (const PropertyRow &row, GstDisstabSettings &s)
{
  if (row.alias)
    return row.alias->type;
  switch (row.field (s).kind) {
    case ValueKind::Boolean:
      return G_TYPE_BOOLEAN;
    case ValueKind::Uint:
      return G_TYPE_UINT;
    case ValueKind::Double:
      return G_TYPE_DOUBLE;
    case ValueKind::Enum:
      return row.enum_type ();
    case ValueKind::String:
      break;
  }
  return G_TYPE_STRING;
}

void
get_value (const PropertyRow &row, const GstDisstabSettings &s, GValue *value)
{
  if (row.alias) {
    row.alias->get (s, value);
    return;
  }
  /* the accessor only takes the field's address */
  const FieldRef f = row.field (const_cast<GstDisstabSettings &> (s));
  switch (f.kind) {
    case ValueKind::Boolean:
      g_value_set_boolean (value, *static_cast<bool *> (f.field));
      break;
    case ValueKind::Uint:
      g_value_set_uint (value, (guint)MAX (*static_cast<int *> (f.field), 0));
      break;
    case ValueKind::Double:
      g_value_set_double (value, *static_cast<double *> (f.field));
      break;
    case ValueKind::Enum: {
      int v;
      std::memcpy (&v, f.field, sizeof v);
      g_value_set_enum (value, v);
      break;
    }
    case ValueKind::String: {
      const std::string &str = *static_cast<std::string *> (f.field);
      /* unset reads back as NULL */
      g_value_set_string (value, str.empty () ? NULL : str.c_str ());
      break;
    }
  }
}

template <typename T>
bool
update (void *field, T value)
{
  T &current = *static_cast<T *> (field);

  if (current == value)
    return false;
  current = value;
  return true;
}

/* TRUE: the value changed */
bool
set_value (const PropertyRow &row, GstDisstabSettings &s, const GValue *value,
    bool *reconfigures)
{
  if (row.alias) {
    *reconfigures = true;
    return row.alias->set (s, value);
  }
  const FieldRef f = row.field (s);
  *reconfigures = f.reconfigures;
  switch (f.kind) {
    case ValueKind::Boolean:
      return update<bool> (f.field, g_value_get_boolean (value));
    case ValueKind::Uint:
      return update<int> (f.field, (int)g_value_get_uint (value));
    case ValueKind::Double:
      return update<double> (f.field, g_value_get_double (value));
    case ValueKind::Enum: {
      const int v = g_value_get_enum (value);
      int current;
      std::memcpy (&current, f.field, sizeof current);
      if (current == v)
        return false;
      std::memcpy (f.field, &v, sizeof v);
      return true;
    }
    case ValueKind::String: {
      const gchar *str = g_value_get_string (value);
      return update<std::string> (f.field, str ? str : "");
    }
  }
  return false;
}

GParamSpec *
make_spec (const PropertyRow &row, GstDisstabSettings &s)
{
  GValue def = G_VALUE_INIT;
  GParamSpec *spec = NULL;

  g_value_init (&def, value_type (row, s));
  get_value (row, s, &def);
  switch (G_TYPE_FUNDAMENTAL (G_VALUE_TYPE (&def))) {
    case G_TYPE_BOOLEAN:
      spec = g_param_spec_boolean (row.name, row.nick, row.blurb,
          g_value_get_boolean (&def), row.flags);
      break;
    case G_TYPE_UINT:
      spec =
          g_param_spec_uint (row.name, row.nick, row.blurb, (guint)row.minimum,
              (guint)row.maximum, g_value_get_uint (&def), row.flags);
      break;
    case G_TYPE_DOUBLE:
      spec = g_param_spec_double (row.name, row.nick, row.blurb, row.minimum,
          row.maximum, g_value_get_double (&def), row.flags);
      break;
    case G_TYPE_ENUM:
      spec = g_param_spec_enum (row.name, row.nick, row.blurb,
          G_VALUE_TYPE (&def), g_value_get_enum (&def), row.flags);
      gst_type_mark_as_plugin_api (G_VALUE_TYPE (&def), (GstPluginAPIFlags)0);
      break;
    case G_TYPE_STRING:
      spec = g_param_spec_string (row.name, row.nick, row.blurb,
          g_value_get_string (&def), row.flags);
      break;
    default:
      g_assert_not_reached ();
  }
  g_value_unset (&def);
  return spec;
}

const PropertyRow *
find_row (guint prop_id)
{
  return prop_id >= 1 && prop_id <= kNumProperties ? &kProperties[prop_id - 1]
                                                   : NULL;
}

} /* namespace */

void
gst_disstab_install_properties (GObjectClass *klass)
{
  GstDisstabSettings defaults;

  for (guint i = 0; i < kNumProperties; i++)
    g_object_class_install_property (klass, i + 1,
        make_spec (kProperties[i], defaults));
}

gboolean
gst_disstab_settings_set (GstDisstabSettings *settings, guint prop_id,
    const GValue *value)
{
  const PropertyRow *row = find_row (prop_id);
  bool reconfigures = false;

  if (!row)
    return FALSE;
  if (set_value (*row, *settings, value, &reconfigures) && reconfigures)
    settings->dirty = true;
  return TRUE;
}

gboolean
gst_disstab_settings_get (const GstDisstabSettings *settings, guint prop_id,
    GValue *value)
{
  const PropertyRow *row = find_row (prop_id);

  if (!row)
    return FALSE;
  get_value (*row, *settings, value);
  return TRUE;
}
