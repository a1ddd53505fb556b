/* disstab: digital video stabilization for GStreamer
 *
 * This library is free software; you can redistribute it and/or
 * modify it under the terms of the GNU Lesser General Public
 * License as published by the Free Software Foundation; either
 * version 2.1 of the License, or (at your option) any later version.
 */
#ifndef __GST_DISSTAB_PROPERTIES_H__
#define __GST_DISSTAB_PROPERTIES_H__

#include <gst/gst.h>

#include "disstab/config.hpp"
#include "disstab/recommended_config.hpp"

/* Property values, written by the application, read by the streaming
 * thread at frame boundaries. The element guards them with its
 * GST_OBJECT_LOCK. */
struct GstDisstabSettings
{
  /* what the core gets, as it is; the element's defaults are the core's
   * recommended settings (src/disstab/recommended_config.hpp) */
  disstab::StabilizerConfig config = disstab::recommended_config ();
  bool post_messages = false; /* the element's own; read at every frame */
  bool dirty = false;         /* config changed since the core took it */
};

/* Installs every property of the table (gstdisstabproperties.cpp), with
 * the core's defaults; property ids are table rows. */
void gst_disstab_install_properties (GObjectClass *klass);

/* FALSE: @prop_id is not one of the table's. */
gboolean gst_disstab_settings_set (GstDisstabSettings *settings, guint prop_id,
    const GValue *value);
gboolean gst_disstab_settings_get (const GstDisstabSettings *settings,
    guint prop_id, GValue *value);

#endif /* __GST_DISSTAB_PROPERTIES_H__ */
