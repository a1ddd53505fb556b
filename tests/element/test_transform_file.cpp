// transform-file / transform-input: a file written while stabilizing at
// 640x480 and applied with transform-input at 640x480 gives back the same
// output frames; at 1280x720 the same correction in normalised units (2x in
// x, 1.5x in y in pixels); resmooth re-smooths the file's raw path; frames
// are found by timestamp; an unreadable file fails the state change.

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "element_harness.hpp"
#include "stabilized_output.hpp"

using namespace element_test;

namespace {

const int kW = 640, kH = 480, kFrames = 30;

std::string temp_path(const char* name) {
    const char* dir = g_get_tmp_dir();
    return std::string(dir) + "/disstab-element-" + std::to_string(getpid()) + "-" + name;
}

const Shaky& clip() {
    static const Shaky s = shaky({kW, kH}, kFrames, /*colour=*/false, 5.0, 0.6);
    return s;
}

struct Run {
    std::vector<GstBuffer*> out;
    std::vector<Motion> messages;
    std::vector<GstMessage*> others;  // the bus's other messages
    ~Run() {
        unref_all(out);
        for (GstMessage* m : others) gst_message_unref(m);
    }
    int count(GstMessageType type) const {
        int n = 0;
        for (GstMessage* m : others) n += GST_MESSAGE_TYPE(m) == type;
        return n;
    }
};

// The element built from `launch` (a gst-launch description starting with
// disstab): the file properties must be set before the harness starts it,
// and a parsed description sets them in NULL.
struct FileStream {
    explicit FileStream(const std::string& launch) {
        h = gst_harness_new_parse(launch.c_str());
        bus = gst_bus_new();
        gst_element_set_bus(h->element, bus);
    }
    ~FileStream() {
        while (GstMessage* m = gst_bus_pop(bus)) gst_message_unref(m);
        gst_element_set_bus(h->element, nullptr);
        gst_object_unref(bus);
        gst_harness_teardown(h);
    }
    GstHarness* h = nullptr;
    GstBus* bus = nullptr;
};

// clip() frames (resized to w x h) with the given indices' timestamps,
// through "disstab post-messages=true <props>".
void run(Run& r, int w, int h, const std::string& props, const std::vector<int>& indices = {}) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, w, h);
    FileStream s("disstab post-messages=true border=black crop-budget=0 " + props);
    gst_harness_set_src_caps(s.h, gst_video_info_to_caps(&info));
    for (int k = 0; k < (indices.empty() ? kFrames : int(indices.size())); ++k) {
        const int i = indices.empty() ? k : indices[k];
        cv::Mat f = clip().images[i];
        if (w != kW || h != kH) cv::resize(f, f, {w, h}, 0, 0, cv::INTER_LINEAR);
        GstBuffer* b = make_frame(info, f);
        stamp(b, i);
        fail_unless_equals_int(gst_harness_push(s.h, b), GST_FLOW_OK);
    }
    fail_unless(gst_harness_push_event(s.h, gst_event_new_eos()));
    while (GstBuffer* b = gst_harness_try_pull(s.h)) r.out.push_back(b);
    r.messages = pop_frame_messages(s.h->element, &r.others);
    fail_unless_equals_int(int(r.out.size()), int(r.messages.size()));
}

int count_lines(const std::string& path) {
    std::ifstream in(path);
    int n = 0;
    for (std::string line; std::getline(in, line);) ++n;
    return n;
}

}  // namespace

// Write, read back at the same size: the same output frames, byte for byte.
GST_START_TEST(test_round_trip_same_output) {
    const std::string path = temp_path("roundtrip.csv");
    Run written, replayed;
    run(written, kW, kH, "transform-file=" + path);
    fail_unless_equals_int(count_lines(path),
                           kFrames + 2);  // version line, column names, one per frame
    run(replayed, kW, kH, "transform-input=" + path);
    fail_unless_equals_int(int(replayed.out.size()), kFrames);
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, kW, kH);
    int corrected = 0;
    for (int i = 0; i < kFrames; ++i) {
        fail_unless(frames_identical(written.out[i], replayed.out[i], info), "frame %d differs", i);
        fail_unless(std::abs(written.messages[i].correction_x - replayed.messages[i].correction_x) <
                    1e-9);
        fail_unless(std::abs(written.messages[i].correction_theta -
                             replayed.messages[i].correction_theta) < 1e-9);
        corrected += std::abs(written.messages[i].correction_x) > 1.0;
    }
    fail_unless(corrected > kFrames / 3, "only %d corrected frames", corrected);
    std::remove(path.c_str());
}
GST_END_TEST;

// Detect at 640x480, apply at 1280x720: the correction is the same fraction
// of the frame (2x px in x, 1.5x in y), the angle the same; and the output,
// scaled back down, looks like the 640x480 output.
GST_START_TEST(test_apply_at_another_resolution) {
    const std::string path = temp_path("resize.csv");
    Run small, big;
    run(small, kW, kH, "transform-file=" + path);
    run(big, 1280, 720, "transform-input=" + path);
    fail_unless_equals_int(int(big.out.size()), kFrames);
    double worst = 0;
    const GstVideoInfo small_info = video_info(GST_VIDEO_FORMAT_GRAY8, kW, kH);
    const GstVideoInfo big_info = video_info(GST_VIDEO_FORMAT_GRAY8, 1280, 720);
    for (int i = 0; i < kFrames; ++i) {
        const Motion &s = small.messages[i], &b = big.messages[i];
        fail_unless(std::abs(b.correction_x - 2.0 * s.correction_x) < 1e-9, "frame %d: x %g vs %g",
                    i, b.correction_x, s.correction_x);
        fail_unless(std::abs(b.correction_y - 1.5 * s.correction_y) < 1e-9, "frame %d: y %g vs %g",
                    i, b.correction_y, s.correction_y);
        fail_unless(std::abs(b.correction_theta - s.correction_theta) < 1e-12);
        fail_unless(std::abs(b.dx - 2.0 * s.dx) < 1e-9 &&
                    std::abs(b.confidence - s.confidence) < 1e-12);
        fail_unless(b.timestamp == s.timestamp);
        // pixels: 1280x720 output scaled to 640x480 against the 640x480 output
        // (a rotation under the change of aspect ratio is only approximate:
        // compare the middle)
        cv::Mat down;
        cv::resize(planes_of(big.out[i], big_info).at(0), down, {kW, kH}, 0, 0, cv::INTER_AREA);
        const cv::Mat ref = planes_of(small.out[i], small_info).at(0);
        const cv::Rect inner(120, 90, kW - 240, kH - 180);
        cv::Mat d;
        cv::absdiff(down(inner), ref(inner), d);
        worst = std::max(worst, cv::mean(d)[0]);
    }
    std::printf(
        "transform-input at 1280x720 from 640x480: worst mean |downscaled - 640x480 output| %.2f "
        "grey levels\n",
        worst);
    fail_unless(worst < 6.0, "outputs differ by %g grey levels", worst);
    std::remove(path.c_str());
}
GST_END_TEST;

// resmooth with the same smoother gives the same output; with a longer
// smoother its own (and its latency).
GST_START_TEST(test_resmooth) {
    const std::string path = temp_path("resmooth.csv");
    Run written, same, longer;
    // kalman: the planner, in resmooth, plans the whole recorded path instead
    run(written, kW, kH, "smoother=kalman transform-file=" + path);
    run(same, kW, kH, "smoother=kalman transform-input-mode=resmooth transform-input=" + path);
    for (int i = 0; i < kFrames; ++i) {
        fail_unless(
            std::abs(written.messages[i].correction_x - same.messages[i].correction_x) < 1e-6,
            "frame %d", i);
        fail_unless(std::abs(written.messages[i].path_x - same.messages[i].path_x) < 1e-6,
                    "frame %d", i);
    }
    run(longer, kW, kH,
        "transform-input-mode=resmooth smoother=moving-average lookahead=6 transform-input=" +
            path);
    fail_unless_equals_int(int(longer.out.size()), kFrames);
    double differs = 0;
    for (int i = 0; i < kFrames; ++i) {
        fail_unless(std::abs(written.messages[i].path_x - longer.messages[i].path_x) < 1e-6);
        differs = std::max(
            differs, std::abs(written.messages[i].correction_x - longer.messages[i].correction_x));
    }
    fail_unless(differs > 0.5, "the longer smoother changed nothing (%g)", differs);
    std::remove(path.c_str());
}
GST_END_TEST;

// Records are found by timestamp: a stream that lost frame 7 still gets
// each frame's own correction; frames after the file's end pass
// uncorrected with one warning.
GST_START_TEST(test_found_by_timestamp) {
    const std::string path = temp_path("pts.csv");
    Run written;
    run(written, kW, kH, "transform-file=" + path);
    std::vector<int> indices;
    for (int i = 0; i < kFrames; ++i)
        if (i != 7) indices.push_back(i);
    Run gap;
    run(gap, kW, kH, "transform-input=" + path, indices);
    fail_unless_equals_int(int(gap.messages.size()), kFrames - 1);
    for (size_t k = 0; k < indices.size(); ++k) {
        const Motion &w = written.messages[indices[k]], &g = gap.messages[k];
        fail_unless(std::abs(w.correction_x - g.correction_x) < 1e-9, "frame %d", indices[k]);
        fail_unless(std::abs(w.correction_y - g.correction_y) < 1e-9, "frame %d", indices[k]);
    }

    // A file of the first 10 frames applied to 30: the rest pass unchanged.
    const std::string short_path = temp_path("short.csv");
    {
        std::ifstream in(path);
        std::ofstream out(short_path);
        int n = 0;
        for (std::string line; std::getline(in, line) && n < 12; ++n) out << line << '\n';
    }
    Run partial;
    run(partial, kW, kH, "transform-input=" + short_path);
    fail_unless_equals_int(int(partial.out.size()), kFrames);
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, kW, kH);
    for (int i = 10; i < kFrames; ++i) {
        GstBuffer* in = make_frame(info, clip().images[i]);
        fail_unless(frames_identical(in, partial.out[i], info),
                    "frame %d without a record was changed", i);
        gst_buffer_unref(in);
        fail_unless(partial.messages[i].correction_x == 0.0 && partial.messages[i].zoom == 1.0);
    }
    fail_unless(std::abs(partial.messages[5].correction_x - written.messages[5].correction_x) <
                1e-9);
    fail_unless_equals_int(partial.count(GST_MESSAGE_WARNING), 1);
    std::remove(path.c_str());
    std::remove(short_path.c_str());
}
GST_END_TEST;

// A file that cannot be read fails the state change with RESOURCE/OPEN_READ;
// one that cannot be written with RESOURCE/OPEN_WRITE.
GST_START_TEST(test_unreadable_file_fails_the_state_change) {
    struct Case {
        const char* property;
        std::string path;
        GstResourceError code;
    };
    const std::string garbage = temp_path("garbage.csv");
    std::ofstream(garbage) << "not,a,transform,file\n";
    for (const Case& c :
         {Case{"transform-input", temp_path("missing.csv"), GST_RESOURCE_ERROR_OPEN_READ},
          Case{"transform-input", garbage, GST_RESOURCE_ERROR_OPEN_READ},
          Case{"transform-file", "/nonexistent-dir/out.csv", GST_RESOURCE_ERROR_OPEN_WRITE}}) {
        GstElement* e = gst_element_factory_make("disstab", nullptr);
        GstBus* bus = gst_bus_new();
        gst_element_set_bus(e, bus);
        g_object_set(e, c.property, c.path.c_str(), NULL);
        fail_unless_equals_int(gst_element_set_state(e, GST_STATE_PAUSED),
                               GST_STATE_CHANGE_FAILURE);
        GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
        fail_unless(m != nullptr, "%s=%s: no error message", c.property, c.path.c_str());
        GError* err = nullptr;
        gst_message_parse_error(m, &err, nullptr);
        fail_unless(err->domain == GST_RESOURCE_ERROR && err->code == c.code, "%s: %s",
                    c.path.c_str(), err->message);
        g_error_free(err);
        gst_message_unref(m);
        gst_element_set_state(e, GST_STATE_NULL);
        gst_element_set_bus(e, nullptr);
        gst_object_unref(bus);
        gst_object_unref(e);
    }
    std::remove(garbage.c_str());
}
GST_END_TEST;

// The file properties are read when the element starts: set in PLAYING
// they are ignored (and keep their value).
GST_START_TEST(test_file_properties_only_in_ready) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, kW, kH);
    Stream stream(info, {});
    g_object_set(stream.element(), "transform-file", "/tmp/should-not-be-set.csv", NULL);
    gchar* value = nullptr;
    g_object_get(stream.element(), "transform-file", &value, NULL);
    fail_unless(value == nullptr, "transform-file became %s in PLAYING", value);
    g_free(value);
}
GST_END_TEST;

static Suite* transform_file_suite(void) {
    Suite* s = suite_create("disstab-transform-file");
    TCase* tc = tcase_create("transform-file");
    tcase_set_timeout(tc, 240);
    suite_add_tcase(s, tc);
    tcase_add_test(tc, test_round_trip_same_output);
    tcase_add_test(tc, test_apply_at_another_resolution);
    tcase_add_test(tc, test_resmooth);
    tcase_add_test(tc, test_found_by_timestamp);
    tcase_add_test(tc, test_unreadable_file_fails_the_state_change);
    tcase_add_test(tc, test_file_properties_only_in_ready);
    return s;
}

GST_CHECK_MAIN(transform_file);
