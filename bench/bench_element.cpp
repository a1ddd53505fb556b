// Frames per second of the disstab element itself: pre-rendered raw I420
// frames of a synthetic shaky scene pushed from appsrc, disstab, fakesink.
// Decoding and rendering are outside the timed region.
//
//   GST_PLUGIN_PATH=build/gst taskset -c 0 build/bench/bench-element
//       --size 640x480 --frames 200 [--method kmeans] [--smoother kalman]
//       [--extra "prop=value ..."] [--dump FILE]
// --dump writes the same raw I420 frames to FILE (for ffmpeg's deshake on
// the same input, bench/run-performance.sh) instead of running.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <opencv2/imgproc.hpp>

#include "synthetic/synthetic_scene.hpp"

using namespace disstab;

int main(int argc, char** argv) {
    gst_init(&argc, &argv);
    int width = 640, height = 480, frames = 200;
    std::string method = "kmeans", smoother = "kalman", extra, dump;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--size"))
            std::sscanf(argv[i + 1], "%dx%d", &width, &height);
        else if (!std::strcmp(argv[i], "--frames"))
            frames = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--method"))
            method = argv[i + 1];
        else if (!std::strcmp(argv[i], "--smoother"))
            smoother = argv[i + 1];
        else if (!std::strcmp(argv[i], "--extra"))
            extra = argv[i + 1];
        else if (!std::strcmp(argv[i], "--dump"))
            dump = argv[i + 1];
    }
    // A short loop of distinct frames keeps memory bounded at 1080p.
    const int distinct = std::min(frames, 60);
    synth::SyntheticScene scene({width, height}, 3, /*colour=*/true);
    scene.add_object({cv::Rect2d(width * 0.1, height * 0.2, width * 0.2, height * 0.25),
                      cv::Point2d(width / 160.0, 0.5), 5});
    synth::ShakeProfile profile;
    profile.jitter_px = 4.0 * width / 640.0;
    const auto poses = synth::camera_path(profile, distinct);
    std::vector<GstBuffer*> buffers;
    for (int i = 0; i < distinct; ++i) {
        cv::Mat bgr = scene.render(poses[i], i), i420;
        cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);
        buffers.push_back(gst_buffer_new_memdup(i420.data, i420.total() * i420.elemSize()));
    }

    if (!dump.empty()) {
        FILE* f = std::fopen(dump.c_str(), "wb");
        if (!f) return 1;
        for (int i = 0; i < frames; ++i) {
            GstMapInfo map;
            gst_buffer_map(buffers[i % distinct], &map, GST_MAP_READ);
            std::fwrite(map.data, 1, map.size, f);
            gst_buffer_unmap(buffers[i % distinct], &map);
        }
        std::fclose(f);
        for (auto* b : buffers) gst_buffer_unref(b);
        return 0;
    }

    const std::string desc = "appsrc name=src format=time ! disstab name=stab method=" + method +
                             " smoother=" + smoother + " " + extra + " ! fakesink sync=false";
    GError* err = nullptr;
    // Fatal errors: without them a missing element (disstab not on
    // GST_PLUGIN_PATH) gives a half-linked pipeline, and the blocking
    // appsrc then waits forever instead of failing.
    GstElement* pipeline =
        gst_parse_launch_full(desc.c_str(), nullptr, GST_PARSE_FLAG_FATAL_ERRORS, &err);
    if (!pipeline) {
        std::fprintf(stderr, "pipeline: %s\n", err ? err->message : "?");
        return 1;
    }
    GstElement* src = gst_bin_get_by_name(GST_BIN(pipeline), "src");
    GstCaps* caps = gst_caps_new_simple("video/x-raw", "format", G_TYPE_STRING, "I420", "width",
                                        G_TYPE_INT, width, "height", G_TYPE_INT, height,
                                        "framerate", GST_TYPE_FRACTION, 30, 1, NULL);
    g_object_set(src, "caps", caps, "block", TRUE, "max-bytes", guint64(8) * width * height, NULL);
    gst_caps_unref(caps);
    gst_element_set_state(pipeline, GST_STATE_PLAYING);

    // CPU time of the whole process (every thread of the pipeline) next to
    // the wall clock: on a shared core it is what the element costs, the
    // wall clock also holds whatever else ran there.
    auto cpu_now = [] {
        timespec ts{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return ts.tv_sec + 1e-9 * ts.tv_nsec;
    };
    const double c0 = cpu_now();
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < frames; ++i) {
        GstBuffer* b = gst_buffer_copy(buffers[i % distinct]);
        GST_BUFFER_PTS(b) = gst_util_uint64_scale(i, GST_SECOND, 30);
        GST_BUFFER_DURATION(b) = GST_SECOND / 30;
        if (gst_app_src_push_buffer(GST_APP_SRC(src), b) != GST_FLOW_OK) break;
    }
    gst_app_src_end_of_stream(GST_APP_SRC(src));
    GstBus* bus = gst_element_get_bus(pipeline);
    GstMessage* msg = gst_bus_timed_pop_filtered(
        bus, GST_CLOCK_TIME_NONE, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    const auto t1 = std::chrono::steady_clock::now();
    const double cpu_s = cpu_now() - c0;
    int rc = 0;
    if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
        GError* e = nullptr;
        gst_message_parse_error(msg, &e, nullptr);
        std::fprintf(stderr, "error: %s\n", e->message);
        g_error_free(e);
        rc = 1;
    }
    const double s = std::chrono::duration<double>(t1 - t0).count();
    if (!rc)
        std::printf("%s %s %dx%d frames=%d fps=%.1f ms/frame=%.2f cpu_fps=%.1f cpu_ms/frame=%.2f\n",
                    method.c_str(), smoother.c_str(), width, height, frames, frames / s,
                    1000.0 * s / frames, frames / cpu_s, 1000.0 * cpu_s / frames);
    gst_message_unref(msg);
    gst_object_unref(bus);
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(src);
    gst_object_unref(pipeline);
    for (auto* b : buffers) gst_buffer_unref(b);
    return rc;
}
