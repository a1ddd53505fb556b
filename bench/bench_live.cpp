// A live source through the element: does it keep up? A videotestsrc
// is-live=true at the given size and rate, disstab, and a clock-synced
// fakesink with QoS on, as a live pipeline would run. A frame the element
// cannot finish in time reaches the sink late: the sink posts a QoS message
// and sends a QoS event upstream, on which the element's base class drops
// frames. Counted: frames out of the element, frames the sink rendered, QoS
// messages, and the worst lateness they report, and the CPU time the whole
// process spent per frame against the frame interval (the room left on the
// core, which a loaded machine does not change, unlike the drops).
//
//   GST_PLUGIN_PATH=build/gst taskset -c 0 build/bench/bench-live
//       [--size 1920x1080] [--fps 30] [--frames 600] [--pattern smpte]
//       [--extra "prop=value ..."]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <sys/resource.h>

#include <gst/gst.h>

namespace {

struct Counts {
    guint64 element_out = 0;
    guint64 qos_messages = 0;
    gint64 worst_lateness_ns = 0;
    guint64 sink_rendered = 0, sink_dropped = 0;
};

double cpu_seconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

GstPadProbeReturn count_buffer(GstPad*, GstPadProbeInfo*, gpointer data) {
    ++*static_cast<guint64*>(data);
    return GST_PAD_PROBE_OK;
}

}  // namespace

int main(int argc, char** argv) {
    gst_init(&argc, &argv);
    int width = 1920, height = 1080, fps = 30, frames = 600;
    std::string pattern = "smpte", extra;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--size"))
            std::sscanf(argv[i + 1], "%dx%d", &width, &height);
        else if (!std::strcmp(argv[i], "--fps"))
            fps = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--frames"))
            frames = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--pattern"))
            pattern = argv[i + 1];
        else if (!std::strcmp(argv[i], "--extra"))
            extra = argv[i + 1];
    }
    const std::string desc =
        "videotestsrc is-live=true num-buffers=" + std::to_string(frames) + " pattern=" + pattern +
        " ! video/x-raw,format=I420,width=" + std::to_string(width) +
        ",height=" + std::to_string(height) + ",framerate=" + std::to_string(fps) +
        "/1 ! disstab name=stab " + extra + " ! fakesink name=sink sync=true qos=true";
    GError* err = nullptr;
    GstElement* pipeline =
        gst_parse_launch_full(desc.c_str(), nullptr, GST_PARSE_FLAG_FATAL_ERRORS, &err);
    if (!pipeline) {
        std::fprintf(stderr, "pipeline: %s\n", err ? err->message : "?");
        return 1;
    }
    Counts counts;
    GstElement* stab = gst_bin_get_by_name(GST_BIN(pipeline), "stab");
    GstPad* src = gst_element_get_static_pad(stab, "src");
    gst_pad_add_probe(src, GST_PAD_PROBE_TYPE_BUFFER, count_buffer, &counts.element_out, nullptr);
    gst_object_unref(src);
    gst_object_unref(stab);

    const double cpu_start = cpu_seconds();
    gst_element_set_state(pipeline, GST_STATE_PLAYING);
    GstBus* bus = gst_element_get_bus(pipeline);
    int rc = 0;
    for (bool done = false; !done;) {
        GstMessage* msg = gst_bus_timed_pop_filtered(
            bus, GST_CLOCK_TIME_NONE,
            GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_QOS));
        switch (GST_MESSAGE_TYPE(msg)) {
            case GST_MESSAGE_QOS: {
                ++counts.qos_messages;
                gint64 jitter = 0;
                gst_message_parse_qos_values(msg, &jitter, nullptr, nullptr);
                if (jitter > counts.worst_lateness_ns) counts.worst_lateness_ns = jitter;
                break;
            }
            case GST_MESSAGE_ERROR: {
                GError* e = nullptr;
                gst_message_parse_error(msg, &e, nullptr);
                std::fprintf(stderr, "error: %s\n", e->message);
                g_error_free(e);
                rc = 1;
                done = true;
                break;
            }
            default:
                done = true;
        }
        gst_message_unref(msg);
    }
    const double cpu_used = cpu_seconds() - cpu_start;
    GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), "sink");
    GstStructure* stats = nullptr;
    g_object_get(sink, "stats", &stats, NULL);
    if (stats) {
        gst_structure_get_uint64(stats, "rendered", &counts.sink_rendered);
        gst_structure_get_uint64(stats, "dropped", &counts.sink_dropped);
        gst_structure_free(stats);
    }
    gst_object_unref(sink);
    gst_object_unref(bus);
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(pipeline);
    if (rc) return rc;
    // Frames the source made that never left the element were dropped by it
    // (QoS); the sink's own drops are frames that left it too late.
    const long long lost = (long long)frames - (long long)counts.element_out;
    std::printf(
        "live %dx%d@%d pattern=%s frames=%d element_out=%llu dropped_in_element=%lld "
        "sink_rendered=%llu sink_dropped=%llu qos_messages=%llu worst_lateness_ms=%.2f "
        "cpu_ms_per_frame=%.2f frame_interval_ms=%.2f\n",
        width, height, fps, pattern.c_str(), frames, (unsigned long long)counts.element_out, lost,
        (unsigned long long)counts.sink_rendered, (unsigned long long)counts.sink_dropped,
        (unsigned long long)counts.qos_messages, counts.worst_lateness_ns / 1e6,
        1e3 * cpu_used / double(std::max(1, frames)), 1e3 / fps);
    return 0;
}
