// libFuzzer harness over the element's buffer path: disstab in a GstHarness
// with caps (format among the supported ones, size 1..96 x 1..96, frame rate
// or none), properties and 1-6 buffers decoded from the input bytes. Buffers
// may be truncated or oversized, lack a PTS, go back in time or carry
// DISCONT; the caps may change mid-stream; the stream ends with EOS. Fails
// (abort) on an ERROR message (a core exception reaching the element), on a
// non-finite gdouble in a `disstab` message, or when an output buffer does
// not have the negotiated size; ASan/UBSan report the rest.
//
// The plugin is loaded from the fuzz build tree (DISSTAB_FUZZ_PLUGIN_DIR,
// set by tests/fuzz/meson.build), with a private registry and no system
// plugins. Build and run: scripts/fuzz.sh (docs/reliability.md, "Fuzzing").

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/video/video.h>

namespace {

const char* const kFormats[] = {"I420", "NV12", "GRAY8", "RGBA", "BGRA", "RGBx", "BGRx"};

[[noreturn]] void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz_element: %s\n", what.c_str());
    std::abort();
}

// Every message on the bus: no ERROR, every gdouble of a `disstab` message finite.
void check_bus(GstBus* bus) {
    while (GstMessage* m = gst_bus_pop(bus)) {
        if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
            GError* err = nullptr;
            gchar* dbg = nullptr;
            gst_message_parse_error(m, &err, &dbg);
            fail(std::string("ERROR message: ") + (err ? err->message : "?") + " (" +
                 (dbg ? dbg : "") + ")");
        }
        const GstStructure* s = gst_message_get_structure(m);
        if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT && s &&
            gst_structure_has_name(s, "disstab")) {
            for (int i = 0; i < gst_structure_n_fields(s); ++i) {
                const char* name = gst_structure_nth_field_name(s, i);
                const GValue* v = gst_structure_get_value(s, name);
                if (G_VALUE_HOLDS_DOUBLE(v) && !std::isfinite(g_value_get_double(v)))
                    fail(std::string("disstab message field ") + name + " is not finite");
            }
        }
        gst_message_unref(m);
    }
}

// A value within the param spec's range, so that the element takes it.
void set_property(GstElement* e, const char* name, FuzzedDataProvider& in) {
    GParamSpec* p = g_object_class_find_property(G_OBJECT_GET_CLASS(e), name);
    if (!p) return;
    if (G_IS_PARAM_SPEC_ENUM(p)) {
        GEnumClass* k = G_PARAM_SPEC_ENUM(p)->enum_class;
        g_object_set(e, name, k->values[in.ConsumeIntegralInRange<guint>(0, k->n_values - 1)].value,
                     nullptr);
    } else if (G_IS_PARAM_SPEC_UINT(p)) {
        GParamSpecUInt* u = G_PARAM_SPEC_UINT(p);
        g_object_set(e, name,
                     in.ConsumeIntegralInRange<guint>(u->minimum, std::min<guint>(u->maximum, 8)),
                     nullptr);
    } else if (G_IS_PARAM_SPEC_DOUBLE(p)) {
        GParamSpecDouble* d = G_PARAM_SPEC_DOUBLE(p);
        const double hi = std::min(d->maximum, 100.0);
        const double v = in.ConsumeBool() ? (in.ConsumeBool() ? d->minimum : hi)
                                          : in.ConsumeFloatingPointInRange(d->minimum, hi);
        g_object_set(e, name, v, nullptr);
    } else if (G_IS_PARAM_SPEC_BOOLEAN(p)) {
        g_object_set(e, name, gboolean(in.ConsumeBool()), nullptr);
    }
}

GstCaps* make_caps(const char* format, int w, int h, bool rate) {
    GstCaps* c = gst_caps_new_simple("video/x-raw", "format", G_TYPE_STRING, format, "width",
                                     G_TYPE_INT, w, "height", G_TYPE_INT, h, nullptr);
    gst_caps_set_simple(c, "framerate", GST_TYPE_FRACTION, rate ? 30 : 0, 1, nullptr);
    return c;
}

// On the harness's sink pad, in arrival order: each buffer must be a whole
// frame of the caps that came before it.
GstPadProbeReturn check_output(GstPad*, GstPadProbeInfo* info, gpointer data) {
    auto* out = static_cast<GstVideoInfo*>(data);
    const bool is_buffer = GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER;
    if (GstEvent* ev = is_buffer ? nullptr : GST_PAD_PROBE_INFO_EVENT(info);
        ev && GST_EVENT_TYPE(ev) == GST_EVENT_CAPS) {
        GstCaps* caps = nullptr;
        gst_event_parse_caps(ev, &caps);
        if (!gst_video_info_from_caps(out, caps)) fail("output caps are not video");
    } else if (GstBuffer* b = is_buffer ? GST_PAD_PROBE_INFO_BUFFER(info) : nullptr) {
        if (GST_VIDEO_INFO_FORMAT(out) == GST_VIDEO_FORMAT_UNKNOWN)
            fail("a buffer before any caps");
        if (gst_buffer_get_size(b) < out->size)
            fail("output buffer of " + std::to_string(gst_buffer_get_size(b)) +
                 " bytes, its caps " + std::to_string(out->width) + "x" +
                 std::to_string(out->height) + " " +
                 gst_video_format_to_string(GST_VIDEO_INFO_FORMAT(out)) + " need " +
                 std::to_string(out->size));
    }
    return GST_PAD_PROBE_OK;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // The plugin from the build tree only; its registry in the build tree.
    g_setenv("GST_PLUGIN_PATH_1_0", DISSTAB_FUZZ_PLUGIN_DIR, TRUE);
    g_setenv("GST_PLUGIN_SYSTEM_PATH_1_0", "", TRUE);
    g_setenv("GST_REGISTRY_1_0", DISSTAB_FUZZ_PLUGIN_DIR "/fuzz-registry.bin", TRUE);
    g_setenv("GST_REGISTRY_FORK", "no", TRUE);  // the scanner is not sanitized
    gst_init(nullptr, nullptr);
    GstElement* e = gst_element_factory_make("disstab", nullptr);
    if (!e) fail("disstab not found in " DISSTAB_FUZZ_PLUGIN_DIR);
    gst_object_unref(e);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    FuzzedDataProvider in(data, size);
    GstHarness* h = gst_harness_new("disstab");
    GstElement* e = h->element;
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(e, bus);
    GstVideoInfo out_info;
    gst_video_info_init(&out_info);
    gst_pad_add_probe(
        h->sinkpad,
        GstPadProbeType(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
        check_output, &out_info, nullptr);
    g_object_set(e, "threads", 1u, "post-messages", TRUE, nullptr);
    for (const char* name :
         {"method", "smoother", "lookahead", "analysis-scale", "compensation", "border",
          "motion-model", "tripod", "max-shift-x", "max-shift-y", "max-angle", "zoom-percent",
          "zoom-speed", "kmeans-flow", "kalman-process-noise"})
        if (in.ConsumeIntegralInRange(0, 2) == 0) set_property(e, name, in);

    auto new_caps = [&](GstVideoInfo* info) {
        const char* format =
            kFormats[in.ConsumeIntegralInRange<std::size_t>(0, G_N_ELEMENTS(kFormats) - 1)];
        const int w = in.ConsumeIntegralInRange(1, 96), h_px = in.ConsumeIntegralInRange(1, 96);
        GstCaps* caps = make_caps(format, w, h_px, in.ConsumeBool());
        gst_video_info_from_caps(info, caps);
        gst_harness_set_src_caps(h, caps);  // takes caps
    };
    GstVideoInfo info;
    new_caps(&info);

    const int buffers = in.ConsumeIntegralInRange(1, 6);
    GstClockTime pts = 0;
    for (int i = 0; i < buffers; ++i) {
        if (i > 0 && in.ConsumeIntegralInRange(0, 9) == 0) new_caps(&info);
        // Mostly the negotiated size; sometimes truncated, sometimes longer.
        gsize len = info.size;
        switch (in.ConsumeIntegralInRange(0, 7)) {
            case 0:
                len = in.ConsumeIntegralInRange<gsize>(0, info.size);
                break;
            case 1:
                len = info.size + in.ConsumeIntegralInRange<gsize>(1, 64);
                break;
            default:
                break;
        }
        GstBuffer* buf = gst_buffer_new_allocate(nullptr, len, nullptr);
        GstMapInfo map;
        gst_buffer_map(buf, &map, GST_MAP_WRITE);
        const std::vector<std::uint8_t> bytes = in.ConsumeBytes<std::uint8_t>(len);
        for (gsize k = 0; k < len; ++k)
            map.data[k] = bytes.empty() ? std::uint8_t(k * 37 + i * 5) : bytes[k % bytes.size()];
        gst_buffer_unmap(buf, &map);
        switch (in.ConsumeIntegralInRange(0, 7)) {
            case 0:
                break;  // no PTS
            case 1:
                pts = pts > GST_SECOND / 10 ? pts - GST_SECOND / 10 : 0;
                GST_BUFFER_PTS(buf) = pts;
                break;
            case 2:
                pts += GST_SECOND;
                GST_BUFFER_PTS(buf) = pts;
                break;
            default:
                pts += GST_SECOND / 30;
                GST_BUFFER_PTS(buf) = pts;
                GST_BUFFER_DURATION(buf) = GST_SECOND / 30;
                break;
        }
        if (in.ConsumeIntegralInRange(0, 7) == 0) GST_BUFFER_FLAG_SET(buf, GST_BUFFER_FLAG_DISCONT);
        gst_harness_push(h, buf);  // a not-negotiated or dropped buffer is fine
        if (in.ConsumeIntegralInRange(0, 15) == 0) {
            gst_harness_push_event(h, gst_event_new_flush_start());
            gst_harness_push_event(h, gst_event_new_flush_stop(TRUE));
            GstSegment segment;
            gst_segment_init(&segment, GST_FORMAT_TIME);
            gst_harness_push_event(h, gst_event_new_segment(&segment));
        }
        while (GstBuffer* out = gst_harness_try_pull(h)) gst_buffer_unref(out);
        check_bus(bus);
    }
    gst_harness_push_event(h, gst_event_new_eos());
    while (GstBuffer* out = gst_harness_try_pull(h)) gst_buffer_unref(out);
    check_bus(bus);
    gst_element_set_bus(e, nullptr);
    gst_object_unref(bus);
    gst_harness_teardown(h);
    return 0;
}
