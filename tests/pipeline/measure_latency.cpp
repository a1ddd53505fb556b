// The latency disstab adds to every frame: the wall-clock time from a
// buffer entering disstab's sink pad to the same buffer (by PTS) leaving
// its src pad, measured with pad probes in
//
//   videotestsrc pattern=smpte horizontal-speed=3 ! video/x-raw,format=I420,width=W,height=H ! disstab ... ! fakesink
//
// (a scrolling test pattern: every frame has motion to estimate and a
// correction to apply). With the default lookahead=0 this is the
// processing time; a look-ahead adds lookahead frame durations on top.
// The same pipeline with `identity` instead of disstab gives the
// measurement's own overhead.
//
//   measure_latency [--width 640] [--height 480] [--frames 300] [--warmup 10] [--element "disstab method=kmeans"]
//
// Prints one line: element, size, frames, mean, median, p95, max (ms).
// Not part of the test suite: `meson test --benchmark --suite latency`
// (docs/reliability.md).

#include <gst/gst.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double thread_cpu_ms() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

struct Timing {
    std::mutex lock;
    std::map<GstClockTime, std::pair<Clock::time_point, double>> entered;
    std::vector<double> ms, cpu_ms;
};

GstPadProbeReturn on_sink(GstPad*, GstPadProbeInfo* info, gpointer data) {
    Timing* t = static_cast<Timing*>(data);
    std::lock_guard<std::mutex> g(t->lock);
    t->entered[GST_BUFFER_PTS(GST_PAD_PROBE_INFO_BUFFER(info))] = {Clock::now(), thread_cpu_ms()};
    return GST_PAD_PROBE_OK;
}

GstPadProbeReturn on_src(GstPad*, GstPadProbeInfo* info, gpointer data) {
    Timing* t = static_cast<Timing*>(data);
    const Clock::time_point now = Clock::now();
    const double cpu = thread_cpu_ms();
    std::lock_guard<std::mutex> g(t->lock);
    auto it = t->entered.find(GST_BUFFER_PTS(GST_PAD_PROBE_INFO_BUFFER(info)));
    if (it != t->entered.end()) {
        t->ms.push_back(std::chrono::duration<double, std::milli>(now - it->second.first).count());
        // same streaming thread in and out with lookahead=0: the CPU the
        // element spent on the frame, insensitive to other processes
        t->cpu_ms.push_back(cpu - it->second.second);
        t->entered.erase(it);
    }
    return GST_PAD_PROBE_OK;
}

}  // namespace

int main(int argc, char** argv) {
    int width = 640, height = 480, frames = 300, warmup = 10;
    std::string element = "disstab";
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--width"))
            width = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--height"))
            height = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--frames"))
            frames = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--warmup"))
            warmup = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--element"))
            element = argv[i + 1];
        else {
            std::fprintf(stderr, "unknown option %s\n", argv[i]);
            return 2;
        }
    }
    gst_init(&argc, &argv);
    const std::string desc = "videotestsrc num-buffers=" + std::to_string(frames + warmup) +
                             " pattern=smpte horizontal-speed=3 ! video/x-raw,format=I420,width=" +
                             std::to_string(width) + ",height=" + std::to_string(height) +
                             ",framerate=30/1 ! " + element + " name=dut ! fakesink sync=false";
    GError* err = nullptr;
    GstElement* pipeline = gst_parse_launch(desc.c_str(), &err);
    if (!pipeline || err) {
        std::fprintf(stderr, "cannot build '%s': %s\n", desc.c_str(), err ? err->message : "?");
        return 77;
    }
    Timing timing;
    GstElement* dut = gst_bin_get_by_name(GST_BIN(pipeline), "dut");
    GstPad* sink = gst_element_get_static_pad(dut, "sink");
    GstPad* src = gst_element_get_static_pad(dut, "src");
    gst_pad_add_probe(sink, GST_PAD_PROBE_TYPE_BUFFER, on_sink, &timing, nullptr);
    gst_pad_add_probe(src, GST_PAD_PROBE_TYPE_BUFFER, on_src, &timing, nullptr);
    gst_object_unref(sink);
    gst_object_unref(src);
    gst_object_unref(dut);

    gst_element_set_state(pipeline, GST_STATE_PLAYING);
    GstBus* bus = gst_element_get_bus(pipeline);
    GstMessage* msg = gst_bus_timed_pop_filtered(
        bus, 600 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    int rc = 0;
    if (!msg || GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
        std::fprintf(stderr, "pipeline failed\n");
        rc = 1;
    }
    if (msg) gst_message_unref(msg);
    gst_object_unref(bus);
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(pipeline);
    if (rc) return rc;

    const size_t skip = std::min<size_t>(warmup, timing.ms.size());
    std::vector<double> ms(timing.ms.begin() + skip, timing.ms.end());
    std::vector<double> cpu(timing.cpu_ms.begin() + skip, timing.cpu_ms.end());
    if (ms.empty()) {
        std::fprintf(stderr, "no frame measured\n");
        return 1;
    }
    double sum = 0, cpu_sum = 0;
    for (double v : ms) sum += v;
    for (double v : cpu) cpu_sum += v;
    std::sort(ms.begin(), ms.end());
    std::sort(cpu.begin(), cpu.end());
    double load[1] = {0};
    if (getloadavg(load, 1) != 1) load[0] = -1;
    std::printf(
        "%-28s %4dx%-4d %3zu frames: wall mean %6.2f median %6.2f p95 %6.2f max %6.2f ms | "
        "thread CPU mean %6.2f median %6.2f ms | load %.1f\n",
        element.c_str(), width, height, ms.size(), sum / ms.size(), ms[ms.size() / 2],
        ms[std::min(ms.size() - 1, size_t(ms.size() * 0.95))], ms.back(), cpu_sum / cpu.size(),
        cpu[cpu.size() / 2], load[0]);
    return 0;
}
