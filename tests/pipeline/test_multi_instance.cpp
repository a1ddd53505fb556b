// Several disstab elements with different `threads` in one process, as an
// application with several cameras has them, run again and again:
//
//   videotestsrc pattern=ball ! tee name=t
//     t. ! queue ! disstab threads=1 ! fakesink
//     t. ! queue ! disstab threads=2 method=block ! fakesink
//     t. ! queue ! disstab threads=0 method=harris ! fakesink
//     t. ! queue ! disstab method=phase lookahead=5 ! fakesink
//     t. ! queue ! disstab threads=3 method=block ! fakesink
//
// (issue 13). Each element's `threads` used to be applied with
// cv::setNumThreads, which is process-wide and rebuilds OpenCV's TBB arena
// while the other elements' streaming threads run in it: about 1 run in 4
// of this pipeline died with SIGSEGV in tbb's terminate. Now an element's
// own loops run on a pool it owns and nothing sets OpenCV's thread count.
//
// Checked, in every iteration: no error on the bus, every branch outputs
// every frame, and the two block branches (threads=2 and threads=3) output
// the same bytes frame for frame (the output does not depend on the thread
// count, even with other elements running beside them).
//
// Usage: test_multi_instance [iterations] (default 20). Exit 0 on success,
// 1 on failure (a crash fails by itself), 77 (skipped) when a plugin is
// missing.

#include <gst/gst.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

namespace {

constexpr int kSkip = 77;
constexpr int kFrames = 60;
constexpr int kBranches = 5;
int failures = 0;

void check(bool ok, const std::string& what) {
    if (!ok) {
        std::printf("FAIL: %s\n", what.c_str());
        ++failures;
    }
}

struct Branch {
    std::mutex lock;
    std::vector<std::uint64_t> hashes;  ///< FNV-1a of each output frame
};

GstPadProbeReturn hash_buffer(GstPad*, GstPadProbeInfo* info, gpointer data) {
    Branch* branch = static_cast<Branch*>(data);
    GstBuffer* buf = GST_PAD_PROBE_INFO_BUFFER(info);
    GstMapInfo map;
    std::uint64_t h = 1469598103934665603ull;
    if (gst_buffer_map(buf, &map, GST_MAP_READ)) {
        for (gsize i = 0; i < map.size; ++i) h = (h ^ map.data[i]) * 1099511628211ull;
        gst_buffer_unmap(buf, &map);
    }
    std::lock_guard<std::mutex> g(branch->lock);
    branch->hashes.push_back(h);
    return GST_PAD_PROBE_OK;
}

bool run_once(int iteration) {
    const std::string description =
        "videotestsrc num-buffers=" + std::to_string(kFrames) +
        " pattern=ball ! video/x-raw,format=I420,width=320,height=240,framerate=30/1 ! tee name=t "
        "t. ! queue ! disstab name=d0 threads=1 ! fakesink name=s0 "
        "t. ! queue ! disstab name=d1 threads=2 method=block ! fakesink name=s1 "
        "t. ! queue ! disstab name=d2 threads=0 method=harris ! fakesink name=s2 "
        "t. ! queue ! disstab name=d3 method=phase lookahead=5 ! fakesink name=s3 "
        "t. ! queue ! disstab name=d4 threads=3 method=block ! fakesink name=s4";
    GError* error = nullptr;
    GstElement* pipeline = gst_parse_launch(description.c_str(), &error);
    if (!pipeline) {
        std::printf("cannot build the pipeline: %s\n", error ? error->message : "?");
        g_clear_error(&error);
        return false;
    }
    std::vector<Branch> branches(kBranches);
    for (int b = 0; b < kBranches; ++b) {
        const std::string name = "s" + std::to_string(b);
        GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), name.c_str());
        GstPad* pad = gst_element_get_static_pad(sink, "sink");
        gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, hash_buffer, &branches[std::size_t(b)],
                          nullptr);
        gst_object_unref(pad);
        gst_object_unref(sink);
    }

    gst_element_set_state(pipeline, GST_STATE_PLAYING);
    GstBus* bus = gst_element_get_bus(pipeline);
    GstMessage* msg = gst_bus_timed_pop_filtered(
        bus, 120 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    const std::string where = "iteration " + std::to_string(iteration) + ": ";
    check(msg != nullptr, where + "neither EOS nor an error within 120 s");
    if (msg && GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
        GError* err = nullptr;
        gchar* debug = nullptr;
        gst_message_parse_error(msg, &err, &debug);
        check(false, where + "error from " + GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)) + ": " +
                         (err ? err->message : "?") + " (" + (debug ? debug : "") + ")");
        g_clear_error(&err);
        g_free(debug);
    }
    if (msg) gst_message_unref(msg);
    gst_object_unref(bus);
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(pipeline);

    for (int b = 0; b < kBranches; ++b)
        check(branches[std::size_t(b)].hashes.size() == std::size_t(kFrames),
              where + "branch " + std::to_string(b) + " output " +
                  std::to_string(branches[std::size_t(b)].hashes.size()) + " of " +
                  std::to_string(kFrames) + " frames");
    check(branches[1].hashes == branches[4].hashes,
          where + "method=block with threads=2 and threads=3 output different frames");
    return failures == 0;
}

}  // namespace

int main(int argc, char** argv) {
    gst_init(&argc, &argv);
    const int iterations = argc > 1 ? std::atoi(argv[1]) : 20;
    for (const char* factory : {"videotestsrc", "tee", "queue", "fakesink", "disstab"}) {
        GstElementFactory* f = gst_element_factory_find(factory);
        if (!f) {
            std::printf("skipped: no %s element\n", factory);
            return kSkip;
        }
        gst_object_unref(f);
    }
    for (int i = 0; i < iterations && failures == 0; ++i) run_once(i);
    std::printf("%s: %d iterations of 5 disstab elements with threads 1, 2, 0, default and 3\n",
                failures == 0 ? "ok" : "FAIL", iterations);
    return failures == 0 ? 0 : 1;
}
