// Errors: unsupported caps are refused at negotiation (accept-caps, and a
// pipeline that fails with not-negotiated instead of hanging or crashing);
// a failure inside the core (an exception) becomes a GST_ELEMENT_ERROR with
// a readable message and the details in the debug string, never an
// exception through GStreamer's C frames (that would abort the test); an
// invalid buffer from upstream is dropped with one warning.

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "element_harness.hpp"

using namespace element_test;

/// A pipeline from a launch line, run until ERROR or EOS (10 s at most).
struct Outcome {
    bool error = false, eos = false, timeout = false;
    GQuark domain = 0;
    int code = 0;
    std::string message, debug, source;
    GstStateChangeReturn state_change = GST_STATE_CHANGE_SUCCESS;
    int warnings = 0;
};

static Outcome run_pipeline(const std::string& launch) {
    GError* err = nullptr;
    GstElement* pipeline = gst_parse_launch(launch.c_str(), &err);
    fail_unless(pipeline != nullptr && err == nullptr, "cannot build '%s': %s", launch.c_str(),
                err ? err->message : "?");
    Outcome o;
    o.state_change = gst_element_set_state(pipeline, GST_STATE_PLAYING);
    GstBus* bus = gst_element_get_bus(pipeline);
    for (;;) {
        GstMessage* msg = gst_bus_timed_pop_filtered(
            bus, 10 * GST_SECOND,
            GstMessageType(GST_MESSAGE_ERROR | GST_MESSAGE_EOS | GST_MESSAGE_WARNING));
        if (!msg) {
            o.timeout = true;
            break;
        }
        if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_WARNING) {
            ++o.warnings;
            gst_message_unref(msg);
            continue;
        }
        if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
            GError* e = nullptr;
            gchar* dbg = nullptr;
            gst_message_parse_error(msg, &e, &dbg);
            o.error = true;
            o.domain = e->domain;
            o.code = e->code;
            o.message = e->message;
            o.debug = dbg ? dbg : "";
            o.source = GST_OBJECT_NAME(GST_MESSAGE_SRC(msg));
            g_error_free(e);
            g_free(dbg);
        } else {
            o.eos = true;
        }
        gst_message_unref(msg);
        break;
    }
    gst_object_unref(bus);
    fail_unless(gst_element_set_state(pipeline, GST_STATE_NULL) == GST_STATE_CHANGE_SUCCESS);
    gst_object_unref(pipeline);
    return o;
}

// ---------------------------------------------------------------------------
// 1. Unsupported caps.

static const char* const kUnsupported[] = {
    "video/x-raw, format=v210, width=320, height=240, framerate=30/1",
    "video/x-raw, format=GRAY16_BE, width=320, height=240, framerate=30/1",
    "video/x-raw, format=I420_12LE, width=320, height=240, framerate=30/1",
    "video/x-raw, format=ARGB, width=320, height=240, framerate=30/1",
    "video/x-raw(memory:DMABuf), format=I420, width=320, height=240, framerate=30/1",
    "video/x-bayer, format=rggb, width=320, height=240, framerate=30/1",
    "image/jpeg, width=320, height=240, framerate=30/1",
};

GST_START_TEST(test_unsupported_caps_refused) {
    const char* caps_str = kUnsupported[__i__];
    GstElement* e = gst_element_factory_make("disstab", nullptr);
    fail_unless(e != nullptr);
    GstPad* sink = gst_element_get_static_pad(e, "sink");
    GstCaps* caps = gst_caps_from_string(caps_str);
    fail_unless(caps != nullptr);
    fail_if(gst_pad_query_accept_caps(sink, caps), "accepted %s", caps_str);
    // the template is what gst-inspect shows, and it does not intersect
    GstCaps* templ = gst_pad_get_pad_template_caps(sink);
    fail_if(gst_caps_can_intersect(templ, caps), "template intersects %s", caps_str);
    gst_caps_unref(templ);
    gst_caps_unref(caps);
    gst_object_unref(sink);
    gst_object_unref(e);

    // In a harness: the caps event is refused, a buffer is not negotiated.
    GstHarness* h = gst_harness_new("disstab");
    gst_harness_set_src_caps_str(h, caps_str);
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, 320 * 240 * 4, nullptr);
    stamp(buf, 0);
    fail_unless_equals_int(gst_harness_push(h, buf), GST_FLOW_NOT_NEGOTIATED);
    fail_unless(gst_harness_try_pull(h) == nullptr);
    gst_harness_teardown(h);
}
GST_END_TEST;

/// In a pipeline, linking a source that can only produce v210 fails, and
/// the error names the element and the caps it cannot handle.
GST_START_TEST(test_unsupported_caps_pipeline_fails) {
    GError* err = nullptr;
    GstElement* p = gst_parse_launch(
        "videotestsrc num-buffers=5 ! video/x-raw,format=v210,width=64,height=48 ! disstab name=d "
        "! fakesink",
        &err);
    fail_unless(err != nullptr, "v210 linked to disstab");
    const std::string msg = err->message;
    fail_unless(msg.find("d can't handle caps") != std::string::npos &&
                    msg.find("v210") != std::string::npos,
                "unclear reason: '%s'", msg.c_str());
    g_error_free(err);
    if (p) gst_object_unref(p);
}
GST_END_TEST;

/// Mid-stream renegotiation to a format disstab cannot take: the pad
/// refuses the caps event (accept-caps) before the element sees it, the
/// next buffer is not negotiated, the frames held before are not lost
/// (EOS still pushes them out, in the caps they came in), and nothing
/// crashes.
GST_START_TEST(test_renegotiate_to_unsupported) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, 160, 120);
    const Shaky seq = shaky({160, 120}, 6, true);
    Stream s(info, {{"smoother", "moving-average"}, {"lookahead", "3"}});
    for (int i = 0; i < 6; ++i) s.push(seq.images[i], i);
    std::vector<GstBuffer*> early = s.pull_all();
    fail_unless_equals_int(early.size(), 3);
    unref_all(early);
    GstCaps* v210 =
        gst_caps_from_string("video/x-raw, format=v210, width=160, height=120, framerate=30/1");
    gst_harness_push_event(s.harness(), gst_event_new_caps(v210));
    gst_caps_unref(v210);
    GstPad* sink = gst_element_get_static_pad(s.element(), "sink");
    GstCaps* current = gst_pad_get_current_caps(sink);
    GstCaps* before = gst_video_info_to_caps(&info);
    fail_unless(current && gst_caps_is_equal(current, before), "the sink pad took the v210 caps");
    gst_caps_unref(before);
    gst_caps_unref(current);
    gst_object_unref(sink);
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, 160 * 120 * 2, nullptr);
    stamp(buf, 6);
    fail_unless_equals_int(s.push_buffer(buf), GST_FLOW_NOT_NEGOTIATED);
    std::vector<GstBuffer*> held = s.finish();
    fail_unless_equals_int(held.size(), 3);
    for (int k = 0; k < 3; ++k) {
        fail_unless_equals_uint64(GST_BUFFER_PTS(held[k]), frame_pts(3 + k));
        fail_unless_equals_int(gst_buffer_get_size(held[k]), GST_VIDEO_INFO_SIZE(&info));
    }
    unref_all(held);
    fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
}
GST_END_TEST;

/// Interlaced input (docs/element.md, Caps): refused with an error that
/// says why and what to do, from the element; through deinterlace the same
/// source plays.
static const char* const kInterlaceModes[] = {"interleaved", "mixed"};

GST_START_TEST(test_interlaced_refused) {
    const std::string mode = kInterlaceModes[__i__];
    const std::string src =
        "videotestsrc num-buffers=5 ! video/x-raw,format=I420,width=64,height=48,"
        "framerate=30/1,interlace-mode=" +
        mode;
    const Outcome o = run_pipeline(src + " ! disstab name=d ! fakesink");
    fail_unless(o.error, "interlace-mode=%s: no error", mode.c_str());
    fail_unless_equals_string(o.source.c_str(), "d");
    fail_unless(o.domain == GST_STREAM_ERROR && o.code == GST_STREAM_ERROR_FORMAT, "%s",
                o.message.c_str());
    fail_unless(o.message.find("Interlaced") != std::string::npos &&
                    o.message.find("deinterlace") != std::string::npos,
                "unclear message: '%s'", o.message.c_str());
    fail_unless(o.debug.find("interlace-mode=" + mode) != std::string::npos, "debug: '%s'",
                o.debug.c_str());

    const Outcome ok = run_pipeline(src + " ! deinterlace ! disstab ! fakesink");
    fail_unless(ok.eos && !ok.error, "through deinterlace: %s", ok.message.c_str());
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 2. Failures inside the core become element errors.

static std::string temp_path(const char* name) {
    gchar* p = g_build_filename(g_get_tmp_dir(), name, nullptr);
    std::string s = p;
    g_free(p);
    return s;
}

/// transform-input that cannot be opened: the state change fails with
/// RESOURCE/OPEN_READ, the message says what, the debug says which file
/// and why.
GST_START_TEST(test_unreadable_transform_input) {
    const std::string path = temp_path("disstab-errors-no-such-dir/none.csv");
    const Outcome o = run_pipeline("videotestsrc num-buffers=5 ! disstab transform-input=" + path +
                                   " ! fakesink");
    fail_unless(o.error, "no error");
    fail_unless(o.state_change == GST_STATE_CHANGE_FAILURE ||
                o.state_change == GST_STATE_CHANGE_ASYNC);
    fail_unless(o.domain == GST_RESOURCE_ERROR && o.code == GST_RESOURCE_ERROR_OPEN_READ, "%s %d",
                g_quark_to_string(o.domain), o.code);
    fail_unless(o.message == "Could not read the transform file", "message '%s'",
                o.message.c_str());
    fail_unless(o.debug.find(path) != std::string::npos, "debug '%s' does not name the file",
                o.debug.c_str());
    fail_unless(o.debug.find("No such file") != std::string::npos, "debug '%s' does not say why",
                o.debug.c_str());
}
GST_END_TEST;

/// A file that is not a transform file: the same, with the parse error.
GST_START_TEST(test_malformed_transform_input) {
    const std::string path = temp_path("disstab-errors-malformed.csv");
    {
        std::ofstream f(path);
        f << "this is not a transform file\n1,2,3\n";
    }
    const Outcome o = run_pipeline("videotestsrc num-buffers=5 ! disstab transform-input=" + path +
                                   " ! fakesink");
    std::remove(path.c_str());
    fail_unless(o.error, "no error");
    fail_unless(o.domain == GST_RESOURCE_ERROR && o.code == GST_RESOURCE_ERROR_OPEN_READ);
    fail_unless(o.debug.find("not a disstab transform") != std::string::npos, "debug '%s'",
                o.debug.c_str());
}
GST_END_TEST;

/// transform-file on a full disk (/dev/full): the core throws while
/// streaming, on the first frame it writes. The element posts
/// RESOURCE/OPEN_WRITE from the streaming thread, the flow stops with an
/// error and the pipeline shuts down cleanly.
GST_START_TEST(test_write_failure_while_streaming) {
    if (!g_file_test("/dev/full", G_FILE_TEST_EXISTS)) {
        GST_INFO("no /dev/full: skipped");
        return;
    }
    const Outcome o = run_pipeline(
        "videotestsrc num-buffers=20 ! video/x-raw,width=160,height=120 ! disstab "
        "transform-file=/dev/full ! "
        "fakesink");
    fail_if(o.timeout);
    fail_unless(o.error, "no error for a transform file that cannot be written");
    fail_unless(o.source.rfind("disstab", 0) == 0, "error from %s", o.source.c_str());
    fail_unless(o.domain == GST_RESOURCE_ERROR && o.code == GST_RESOURCE_ERROR_OPEN_WRITE, "%s %d",
                g_quark_to_string(o.domain), o.code);
    fail_unless(o.message == "Could not write the transform file", "message '%s'",
                o.message.c_str());
    fail_unless(o.debug.find("/dev/full") != std::string::npos, "debug '%s'", o.debug.c_str());
}
GST_END_TEST;

/// The same in a harness: the push returns GST_FLOW_ERROR (no exception,
/// no abort), and the element can be shut down and started again.
GST_START_TEST(test_write_failure_flow_error) {
    if (!g_file_test("/dev/full", G_FILE_TEST_EXISTS)) return;
    GstHarness* h = gst_harness_new_empty();
    gst_harness_add_parse(h, "disstab transform-file=/dev/full");
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 160, 120);
    gst_harness_set_src_caps(h, gst_video_info_to_caps(&info));
    const Shaky seq = shaky({160, 120}, 3);
    GstBuffer* b = make_frame(info, seq.images[0]);
    stamp(b, 0);
    fail_unless_equals_int(gst_harness_push(h, b), GST_FLOW_ERROR);
    GstMessage* msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    fail_unless(msg != nullptr, "flow error without an error message");
    gst_message_unref(msg);
    // back to READY and up again: writing still fails the same way
    fail_unless(gst_element_set_state(h->element, GST_STATE_READY) == GST_STATE_CHANGE_SUCCESS);
    fail_unless(gst_element_set_state(h->element, GST_STATE_PLAYING) == GST_STATE_CHANGE_SUCCESS);
    gst_harness_set_src_caps(h, gst_video_info_to_caps(&info));
    b = make_frame(info, seq.images[1]);
    stamp(b, 1);
    fail_unless_equals_int(gst_harness_push(h, b), GST_FLOW_ERROR);
    gst_element_set_bus(h->element, nullptr);
    gst_object_unref(bus);
    gst_harness_teardown(h);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 3. Invalid buffers (an upstream bug): dropped, one warning however many,
// the stream goes on and the path restarts after the hole.

GST_START_TEST(test_truncated_buffers_dropped) {
    const int n = 16;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, 320, 240);
    const Shaky seq = shaky({320, 240}, n, true);
    Stream s(info, {{"post-messages", "true"}});
    std::vector<int> good;
    for (int i = 0; i < n; ++i) {
        GstBuffer* b = s.frame(seq.images[i], i);
        if (i == 6 || i == 7 || i == 11) {
            gst_buffer_resize(b, 0, GST_VIDEO_INFO_SIZE(&info) / 2);  // truncated
        } else {
            good.push_back(i);
        }
        fail_unless_equals_int(s.push_buffer(b), GST_FLOW_OK);
    }
    std::vector<GstBuffer*> out = s.finish();
    fail_unless_equals_int(out.size(), good.size());
    for (size_t k = 0; k < out.size(); ++k)
        fail_unless_equals_uint64(GST_BUFFER_PTS(out[k]), frame_pts(good[k]));
    unref_all(out);
    fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
    fail_unless_equals_int(s.count(GST_MESSAGE_WARNING), 1);
    GError* e = nullptr;
    gchar* dbg = nullptr;
    gst_message_parse_warning(s.first(GST_MESSAGE_WARNING), &e, &dbg);
    fail_unless(e->domain == GST_STREAM_ERROR && e->code == GST_STREAM_ERROR_FORMAT);
    fail_unless(std::string(dbg).find("320x240 I420") != std::string::npos, "debug '%s'", dbg);
    g_error_free(e);
    g_free(dbg);
    const auto m = s.motions();
    fail_unless_equals_int(m.size(), good.size());
    for (size_t k = 1; k < m.size(); ++k) {
        const bool after_hole = good[k] - good[k - 1] > 1;
        fail_unless(m[k].analysed == !after_hole, "frame %d: analysed %d", good[k], m[k].analysed);
    }
}
GST_END_TEST;

static Suite* errors_suite(void) {
    Suite* s = suite_create("disstab-errors");
    TCase* tc = tcase_create("errors");
    suite_add_tcase(s, tc);
    tcase_add_loop_test(tc, test_unsupported_caps_refused, 0, G_N_ELEMENTS(kUnsupported));
    tcase_add_test(tc, test_unsupported_caps_pipeline_fails);
    tcase_add_test(tc, test_renegotiate_to_unsupported);
    tcase_add_loop_test(tc, test_interlaced_refused, 0, G_N_ELEMENTS(kInterlaceModes));
    tcase_add_test(tc, test_unreadable_transform_input);
    tcase_add_test(tc, test_malformed_transform_input);
    tcase_add_test(tc, test_write_failure_while_streaming);
    tcase_add_test(tc, test_write_failure_flow_error);
    tcase_add_test(tc, test_truncated_buffers_dropped);
    return s;
}

GST_CHECK_MAIN(errors);
