/* disstab: digital video stabilization for GStreamer
 *
 * This library is free software; you can redistribute it and/or
 * modify it under the terms of the GNU Lesser General Public
 * License as published by the Free Software Foundation; either
 * version 2.1 of the License, or (at your option) any later version.
 */
#ifndef __GST_DISSTAB_H__
#define __GST_DISSTAB_H__

#include <gst/gst.h>
#include <gst/video/video.h>
#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_DISSTAB (gst_disstab_get_type ())
G_DECLARE_FINAL_TYPE (GstDisstab, gst_disstab, GST, DISSTAB, GstVideoFilter)

GST_ELEMENT_REGISTER_DECLARE (disstab);

G_END_DECLS

#endif /* __GST_DISSTAB_H__ */
