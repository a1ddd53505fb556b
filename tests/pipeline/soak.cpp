// Soak: a long stream through disstab, recording this process's resident
// memory, which must stay flat after a warm-up (scripts/soak.sh runs it for
// every method; docs/reliability.md has the results).
//
//   soak --frames 100000 [--width 320] [--height 240] [--element "disstab method=kmeans"]
//        [--sample 1000] [--churn 5000] [--tolerance-mb 8] [--csv FILE]
//
//   videotestsrc pattern=smpte horizontal-speed=3 ! video/x-raw,format=I420,... ! <element> ! fakesink
//
// Every --churn frames the smoother and look-ahead are switched (kalman 0 /
// moving-average 3: a rebuild that finishes the held frames) and every
// other churn a DISCONT-like restart comes from a changed analysis-scale,
// so the rebuild and restart paths are soaked too, not only the steady
// state. Every --sample frames one CSV line: frames, seconds, rss_kb.
// Exit 1 when the RSS after the warm-up (the first 10% of the frames, at
// least 2000) grows by more than --tolerance-mb.

#include <gst/gst.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace {

long rss_kb() {
    std::ifstream f("/proc/self/status");
    std::string key;
    while (f >> key) {
        if (key == "VmRSS:") {
            long kb = 0;
            f >> kb;
            return kb;
        }
        f.ignore(1 << 12, '\n');
    }
    return -1;
}

struct Sample {
    long frames;
    double seconds;
    long rss;
};

struct State {
    GstElement* dut = nullptr;
    long sample_every = 1000, churn_every = 5000;
    bool is_disstab = true;
    std::atomic<long> frames{0};
    std::chrono::steady_clock::time_point start;
    std::vector<Sample> samples;  // written by the streaming thread only, read after EOS
    FILE* csv = nullptr;
};

GstPadProbeReturn on_buffer(GstPad*, GstPadProbeInfo*, gpointer data) {
    State* s = static_cast<State*>(data);
    const long n = ++s->frames;
    if (s->is_disstab && s->churn_every > 0 && n % s->churn_every == 0) {
        const long k = n / s->churn_every;
        if (k % 2)
            gst_util_set_object_arg(G_OBJECT(s->dut), "smoother", "moving-average");
        else
            gst_util_set_object_arg(G_OBJECT(s->dut), "smoother", "kalman");
        g_object_set(s->dut, "lookahead", guint(k % 2 ? 3 : 0), "analysis-scale",
                     k % 4 < 2 ? 0.5 : 0.4, nullptr);
    }
    if (n % s->sample_every == 0) {
        const double t =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - s->start).count();
        s->samples.push_back({n, t, rss_kb()});
        if (s->csv) {
            std::fprintf(s->csv, "%ld,%.2f,%ld\n", n, t, s->samples.back().rss);
            std::fflush(s->csv);
        }
    }
    return GST_PAD_PROBE_OK;
}

}  // namespace

int main(int argc, char** argv) {
    long frames = 100000;
    int width = 320, height = 240;
    double tolerance_mb = 8.0;
    std::string element = "disstab", csv_path;
    State st;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i], v = argv[i + 1];
        if (a == "--frames")
            frames = std::atol(v.c_str());
        else if (a == "--width")
            width = std::atoi(v.c_str());
        else if (a == "--height")
            height = std::atoi(v.c_str());
        else if (a == "--element")
            element = v;
        else if (a == "--sample")
            st.sample_every = std::max(1L, std::atol(v.c_str()));
        else if (a == "--churn")
            st.churn_every = std::atol(v.c_str());
        else if (a == "--tolerance-mb")
            tolerance_mb = std::atof(v.c_str());
        else if (a == "--csv")
            csv_path = v;
        else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    gst_init(&argc, &argv);
    const std::string desc = "videotestsrc num-buffers=" + std::to_string(frames) +
                             " pattern=smpte horizontal-speed=3 ! video/x-raw,format=I420,width=" +
                             std::to_string(width) + ",height=" + std::to_string(height) +
                             ",framerate=30/1 ! " + element + " name=dut ! fakesink sync=false";
    GError* err = nullptr;
    GstElement* pipeline = gst_parse_launch(desc.c_str(), &err);
    if (!pipeline || err) {
        std::fprintf(stderr, "cannot build '%s': %s\n", desc.c_str(), err ? err->message : "?");
        return 77;
    }
    st.dut = gst_bin_get_by_name(GST_BIN(pipeline), "dut");
    st.is_disstab = element.rfind("disstab", 0) == 0;
    if (!csv_path.empty()) {
        st.csv = std::fopen(csv_path.c_str(), "w");
        if (st.csv) std::fprintf(st.csv, "frames,seconds,rss_kb\n");
    }
    GstPad* src = gst_element_get_static_pad(st.dut, "src");
    gst_pad_add_probe(src, GST_PAD_PROBE_TYPE_BUFFER, on_buffer, &st, nullptr);
    gst_object_unref(src);

    st.start = std::chrono::steady_clock::now();
    const long rss_start = rss_kb();
    gst_element_set_state(pipeline, GST_STATE_PLAYING);
    GstBus* bus = gst_element_get_bus(pipeline);
    GstMessage* msg = gst_bus_timed_pop_filtered(
        bus, GST_CLOCK_TIME_NONE, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    int rc = 0;
    if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
        GError* e = nullptr;
        gst_message_parse_error(msg, &e, nullptr);
        std::fprintf(stderr, "error: %s\n", e->message);
        g_error_free(e);
        rc = 1;
    }
    gst_message_unref(msg);
    gst_object_unref(bus);
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(st.dut);
    gst_object_unref(pipeline);
    if (st.csv) std::fclose(st.csv);

    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - st.start).count();
    const long warm_frames = std::max(2000L, frames / 10);
    long warm_rss = -1, peak = 0, last = 0;
    for (const Sample& s : st.samples) {
        if (warm_rss < 0 && s.frames >= warm_frames) warm_rss = s.rss;
        if (warm_rss >= 0) peak = std::max(peak, s.rss);
        last = s.rss;
    }
    const double growth_mb = warm_rss < 0 ? 0.0 : (peak - warm_rss) / 1024.0;
    std::printf(
        "%-34s %dx%d %ld frames in %.0f s (%.0f fps): RSS start %.1f MB, after warm-up (%ld "
        "frames) %.1f MB, "
        "peak %.1f MB, end %.1f MB, growth after warm-up %.2f MB\n",
        element.c_str(), width, height, st.frames.load(), secs, st.frames.load() / secs,
        rss_start / 1024.0, warm_frames, warm_rss / 1024.0, peak / 1024.0, last / 1024.0,
        growth_mb);
    if (st.frames.load() != frames) {
        std::printf("FAIL: %ld of %ld frames came out\n", st.frames.load(), frames);
        rc = 1;
    }
    if (warm_rss < 0) {
        std::printf(
            "FAIL: too few samples to judge the memory (use more --frames or a smaller "
            "--sample)\n");
        rc = 1;
    } else if (growth_mb > tolerance_mb) {
        std::printf("FAIL: resident memory grew by %.2f MB after the warm-up (tolerance %.1f MB)\n",
                    growth_mb, tolerance_mb);
        rc = 1;
    }
    return rc;
}
