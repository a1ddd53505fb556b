// Lifecycle of the element in a GstHarness: state changes with frames in
// between, EOS with and without held look-ahead frames, flushing seeks,
// caps renegotiation, buffers without timestamps, one-frame and empty
// streams. Every held frame must come out exactly once (or be freed on a
// flush / state change), with its timestamps, in the caps it came in.

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "element_harness.hpp"

using namespace element_test;

// ---------------------------------------------------------------------------
// What the element pushed, in order: buffers with the caps they went out in,
// and events.

struct Timeline {
    struct Entry {
        bool is_buffer = false;
        GstEventType event = GST_EVENT_UNKNOWN;
        GstClockTime pts = GST_CLOCK_TIME_NONE;
        guint64 offset = GST_BUFFER_OFFSET_NONE;
        gsize size = 0;
        std::string caps;  // the caps in force on the src pad when the buffer went out
    };
    GMutex lock;
    std::vector<Entry> entries;
    std::string current_caps;

    Timeline() { g_mutex_init(&lock); }
    ~Timeline() { g_mutex_clear(&lock); }

    std::vector<Entry> buffers() {
        std::vector<Entry> out;
        g_mutex_lock(&lock);
        for (const Entry& e : entries)
            if (e.is_buffer) out.push_back(e);
        g_mutex_unlock(&lock);
        return out;
    }
};

static GstPadProbeReturn timeline_probe(GstPad*, GstPadProbeInfo* info, gpointer data) {
    Timeline* t = static_cast<Timeline*>(data);
    Timeline::Entry e;
    g_mutex_lock(&t->lock);
    if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) {
        GstBuffer* b = GST_PAD_PROBE_INFO_BUFFER(info);
        e.is_buffer = true;
        e.pts = GST_BUFFER_PTS(b);
        e.offset = GST_BUFFER_OFFSET(b);
        e.size = gst_buffer_get_size(b);
        e.caps = t->current_caps;
    } else if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM) {
        GstEvent* ev = GST_PAD_PROBE_INFO_EVENT(info);
        e.event = GST_EVENT_TYPE(ev);
        if (e.event == GST_EVENT_CAPS) {
            GstCaps* caps = nullptr;
            gst_event_parse_caps(ev, &caps);
            gchar* s = gst_caps_to_string(caps);
            t->current_caps = s;
            g_free(s);
        }
    }
    t->entries.push_back(e);
    g_mutex_unlock(&t->lock);
    return GST_PAD_PROBE_OK;
}

static gulong watch_src(GstElement* element, Timeline* t) {
    GstPad* src = gst_element_get_static_pad(element, "src");
    if (GstCaps* caps = gst_pad_get_current_caps(src)) {  // sent before the probe was there
        gchar* str = gst_caps_to_string(caps);
        t->current_caps = str;
        g_free(str);
        gst_caps_unref(caps);
    }
    const gulong id = gst_pad_add_probe(
        src, GstPadProbeType(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
        timeline_probe, t, nullptr);
    gst_object_unref(src);
    return id;
}

static std::string caps_string(const GstVideoInfo& info) {
    GstCaps* caps = gst_video_info_to_caps(&info);
    gchar* s = gst_caps_to_string(caps);
    std::string out(s);
    g_free(s);
    gst_caps_unref(caps);
    return out;
}

/// Counts input buffers that were freed: a held frame the element forgets
/// must still be released.
struct FreedCounter {
    int freed = 0;
    static void notify(gpointer data, GstMiniObject*) { ++static_cast<FreedCounter*>(data)->freed; }
    GstBuffer* track(GstBuffer* b) {
        gst_mini_object_weak_ref(GST_MINI_OBJECT(b), notify, this);
        return b;
    }
};

static void push_sticky(GstHarness* h, const GstVideoInfo& info, GstClockTime start = 0) {
    gchar* id = g_strdup_printf("lifecycle-%p", (void*)h);
    fail_unless(gst_harness_push_event(h, gst_event_new_stream_start(id)));
    g_free(id);
    GstCaps* caps = gst_video_info_to_caps(&info);
    fail_unless(gst_harness_push_event(h, gst_event_new_caps(caps)));  // the event refs the caps
    gst_caps_unref(caps);
    GstSegment segment;
    gst_segment_init(&segment, GST_FORMAT_TIME);
    segment.start = start;
    segment.time = start;
    fail_unless(gst_harness_push_event(h, gst_event_new_segment(&segment)));
}

struct SmootherCase {
    const char* smoother;
    const char* lookahead;
    int held;  // frames the element holds back
};

static const SmootherCase kSmoothers[] = {
    {"kalman", "0", 0},
    {"moving-average", "3", 3},
    {"kalman", "5", 5},
};

// ---------------------------------------------------------------------------
// 1. NULL -> PLAYING -> NULL, 20 times, with frames in between: some of them
// held when the element goes down. Every input buffer is released, no
// error, and every cycle starts a new camera path.

GST_START_TEST(test_state_cycles) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, 160, 120);
    const Shaky seq = shaky({160, 120}, 6, true);
    Stream s(info, {{"post-messages", "true"}});
    FreedCounter freed;
    int pushed = 0;

    for (int cycle = 0; cycle < 20; ++cycle) {
        const SmootherCase& sm = kSmoothers[cycle % G_N_ELEMENTS(kSmoothers)];
        fail_unless_equals_int(gst_element_set_state(s.element(), GST_STATE_NULL),
                               GST_STATE_CHANGE_SUCCESS);
        // Properties that rebuild the core, set while stopped.
        gst_util_set_object_arg(G_OBJECT(s.element()), "smoother", sm.smoother);
        gst_util_set_object_arg(G_OBJECT(s.element()), "lookahead", sm.lookahead);
        fail_unless_equals_int(gst_element_set_state(s.element(), GST_STATE_PLAYING),
                               GST_STATE_CHANGE_SUCCESS);
        // Going to NULL dropped the sink pad's sticky events: start over.
        push_sticky(s.harness(), info);
        s.drop_messages();

        const int n = 6;
        for (int i = 0; i < n; ++i) {
            fail_unless_equals_int(s.push_buffer(freed.track(s.frame(seq.images[i], i))),
                                   GST_FLOW_OK);
            ++pushed;
        }
        std::vector<GstBuffer*> out = s.pull_all();
        fail_unless_equals_int(out.size(), n - sm.held);
        for (size_t i = 0; i < out.size(); ++i)
            fail_unless_equals_uint64(GST_BUFFER_PTS(out[i]), frame_pts(i));
        unref_all(out);
        const auto m = s.motions();
        fail_unless_equals_int(m.size(), n - sm.held);
        fail_unless(!m[0].analysed, "cycle %d: the first frame continued the previous cycle's path",
                    cycle);
        if (m.size() > 1) fail_unless(m[1].analysed, "cycle %d: not analysing", cycle);
        fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
        // Every cycle with held frames ends by dropping them on the way down
        // (checked below: they are all freed); every other one with EOS.
        if (cycle % 2 == 0) {
            out = s.finish();
            fail_unless_equals_int(out.size(), sm.held);
            unref_all(out);
        }
    }
    fail_unless_equals_int(gst_element_set_state(s.element(), GST_STATE_NULL),
                           GST_STATE_CHANGE_SUCCESS);
    fail_unless_equals_int(freed.freed, pushed);
    // Leave it running for the harness teardown.
    fail_unless_equals_int(gst_element_set_state(s.element(), GST_STATE_PLAYING),
                           GST_STATE_CHANGE_SUCCESS);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 2. EOS: with the held look-ahead frames (or none), every frame out, in
// order, with its PTS, duration and offsets, before EOS.

GST_START_TEST(test_eos_drains_held_frames) {
    const SmootherCase& sm = kSmoothers[__i__];
    GST_INFO("smoother %s lookahead %s", sm.smoother, sm.lookahead);
    const int n = 10;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 160, 120);
    const Shaky seq = shaky({160, 120}, n);
    Stream s(info, {{"smoother", sm.smoother}, {"lookahead", sm.lookahead}});
    Timeline t;
    watch_src(s.element(), &t);
    FreedCounter freed;
    for (int i = 0; i < n; ++i)
        fail_unless_equals_int(s.push_buffer(freed.track(s.frame(seq.images[i], i))), GST_FLOW_OK);
    std::vector<GstBuffer*> before = s.pull_all();
    fail_unless_equals_int(before.size(), n - sm.held);
    std::vector<GstBuffer*> after = s.finish();
    fail_unless_equals_int(after.size(), sm.held);
    before.insert(before.end(), after.begin(), after.end());
    for (int i = 0; i < n; ++i) {
        GstBuffer* expected = gst_buffer_new();
        stamp(expected, i);
        fail_unless_equals_uint64(GST_BUFFER_PTS(before[i]), GST_BUFFER_PTS(expected));
        fail_unless_equals_uint64(GST_BUFFER_DTS(before[i]), GST_BUFFER_DTS(expected));
        fail_unless_equals_uint64(GST_BUFFER_DURATION(before[i]), GST_BUFFER_DURATION(expected));
        fail_unless_equals_uint64(GST_BUFFER_OFFSET(before[i]), GST_BUFFER_OFFSET(expected));
        fail_unless_equals_uint64(GST_BUFFER_OFFSET_END(before[i]),
                                  GST_BUFFER_OFFSET_END(expected));
        gst_buffer_unref(expected);
    }
    unref_all(before);
    // EOS goes out after the last frame, once.
    int eos = 0;
    bool buffer_after_eos = false;
    for (const auto& e : t.entries) {
        if (e.is_buffer && eos) buffer_after_eos = true;
        if (!e.is_buffer && e.event == GST_EVENT_EOS) ++eos;
    }
    fail_unless_equals_int(eos, 1);
    fail_unless(!buffer_after_eos, "a frame went out after EOS");
    fail_unless_equals_int(freed.freed, n);  // the element holds nothing after EOS
    fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 3. A flushing seek: FLUSH_START, FLUSH_STOP, a new SEGMENT at the seek
// target. No frame from before the seek comes out afterwards (the held ones
// are dropped and freed), the first frame after it starts a new path, and
// buffers pushed while flushing are refused.

GST_START_TEST(test_flushing_seek_no_stale_output) {
    const int n = 10, target = 100;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 160, 120);
    const Shaky before_seek = shaky({160, 120}, n);
    const Shaky after_seek = shaky({160, 120}, n, false, 4.0, 0.5, 23);
    Stream s(info, {{"border", "black"},
                    {"crop-budget", "0"},
                    {"smoother", "moving-average"},
                    {"lookahead", "3"},
                    {"post-messages", "true"}});
    FreedCounter freed;
    for (int i = 0; i < n; ++i)
        fail_unless_equals_int(s.push_buffer(freed.track(s.frame(before_seek.images[i], i))),
                               GST_FLOW_OK);
    std::vector<GstBuffer*> out = s.pull_all();
    fail_unless_equals_int(out.size(), n - 3);
    unref_all(out);

    fail_unless(gst_harness_push_event(s.harness(), gst_event_new_flush_start()));
    GstBuffer* late = s.frame(before_seek.images[0], n);
    fail_unless_equals_int(s.push_buffer(late), GST_FLOW_FLUSHING);
    fail_unless(gst_harness_push_event(s.harness(), gst_event_new_flush_stop(TRUE)));
    fail_unless_equals_int(freed.freed, n);  // the three held frames are gone
    GstSegment segment;
    gst_segment_init(&segment, GST_FORMAT_TIME);
    segment.start = frame_pts(target);
    segment.time = frame_pts(target);
    fail_unless(gst_harness_push_event(s.harness(), gst_event_new_segment(&segment)));
    s.drop_messages();

    for (int i = 0; i < n; ++i) s.push(after_seek.images[i], target + i);
    out = s.finish();
    fail_unless_equals_int(out.size(), n);
    for (int i = 0; i < n; ++i)
        fail_unless(GST_BUFFER_PTS(out[i]) == frame_pts(target + i),
                    "output %d after the seek has PTS %" GST_TIME_FORMAT, i,
                    GST_TIME_ARGS(GST_BUFFER_PTS(out[i])));
    // The first frame after the seek is the seek target, unwarped.
    GstBuffer* first = make_frame(info, after_seek.images[0]);
    fail_unless(frames_identical(first, out[0], info), "the first frame after the seek was warped");
    gst_buffer_unref(first);
    unref_all(out);
    const auto m = s.motions();
    fail_unless_equals_int(m.size(), n);
    fail_unless(!m[0].analysed, "first frame after the seek analysed against a frame before it");
    fail_unless(m[0].correction().is_identity());
    for (int i = 1; i < n; ++i) fail_unless(m[i].analysed);
    fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 4. Caps renegotiation mid-stream, with held frames: I420 320x240 ->
// I420 160x120 -> NV12 160x120. The held frames go out in the caps they
// came in, before the new caps; the frames after it have the new caps, the
// new size, and a restarted (then working) path.

GST_START_TEST(test_caps_renegotiation) {
    const GstVideoInfo infos[] = {
        video_info(GST_VIDEO_FORMAT_I420, 320, 240),
        video_info(GST_VIDEO_FORMAT_I420, 160, 120),
        video_info(GST_VIDEO_FORMAT_NV12, 160, 120),
    };
    const int per_caps = 8;
    Stream s(infos[0], {{"border", "black"},
                        {"crop-budget", "0"},
                        {"smoother", "moving-average"},
                        {"lookahead", "2"},
                        {"post-messages", "true"}});
    Timeline t;
    watch_src(s.element(), &t);
    std::vector<Shaky> seqs;
    for (const GstVideoInfo& info : infos)
        seqs.push_back(
            shaky({GST_VIDEO_INFO_WIDTH(&info), GST_VIDEO_INFO_HEIGHT(&info)}, per_caps, true));

    std::vector<GstBuffer*> out;
    for (size_t c = 0; c < G_N_ELEMENTS(infos); ++c) {
        if (c > 0) s.set_caps(infos[c]);
        for (int i = 0; i < per_caps; ++i) s.push(seqs[c].images[i], c * per_caps + i);
        std::vector<GstBuffer*> o = s.pull_all();
        out.insert(out.end(), o.begin(), o.end());
    }
    std::vector<GstBuffer*> rest = s.finish();
    out.insert(out.end(), rest.begin(), rest.end());
    const int total = per_caps * int(G_N_ELEMENTS(infos));
    fail_unless_equals_int(out.size(), total);

    const auto buffers = t.buffers();
    fail_unless_equals_int(buffers.size(), total);
    for (int i = 0; i < total; ++i) {
        const GstVideoInfo& info = infos[i / per_caps];
        fail_unless_equals_uint64(buffers[i].pts, frame_pts(i));
        fail_unless(buffers[i].caps == caps_string(info),
                    "frame %d went out in caps %s, came in %s", i, buffers[i].caps.c_str(),
                    caps_string(info).c_str());
        fail_unless(buffers[i].size >= GST_VIDEO_INFO_SIZE(&info), "frame %d: %zu bytes", i,
                    buffers[i].size);
    }
    GstCaps* final_caps = gst_pad_get_current_caps(s.harness()->sinkpad);
    gchar* final_str = gst_caps_to_string(final_caps);
    const std::string expected_final = caps_string(infos[2]);
    fail_unless_equals_string(final_str, expected_final.c_str());
    g_free(final_str);
    gst_caps_unref(final_caps);

    const auto m = s.motions();
    fail_unless_equals_int(m.size(), total);
    for (int c = 0; c < int(G_N_ELEMENTS(infos)); ++c) {
        const int first = c * per_caps;
        fail_unless(!m[first].analysed, "caps %d: first frame analysed against the old caps", c);
        fail_unless(m[first].correction().is_identity());
        for (int i = first + 1; i < first + per_caps; ++i)
            fail_unless(m[i].analysed && m[i].confidence > 0.3,
                        "caps %d frame %d: analysed %d confidence %.2f", c, i, m[i].analysed,
                        m[i].confidence);
        // The first frame of each caps is output unwarped, in its own layout.
        GstBuffer* in = make_frame(infos[c], seqs[c].images[0]);
        fail_unless(frames_identical(in, out[first], infos[c]), "caps %d: restarted frame changed",
                    c);
        gst_buffer_unref(in);
    }
    unref_all(out);
    fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 5. Buffers without PTS, DTS, duration or offsets: as many out as in, and
// the same corrections as with timestamps (the path is not restarted).

GST_START_TEST(test_no_timestamps) {
    const SmootherCase& sm = kSmoothers[__i__];
    const int n = 12;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 160, 120);
    const Shaky seq = shaky({160, 120}, n);
    Stream bare(
        info, {{"smoother", sm.smoother}, {"lookahead", sm.lookahead}, {"post-messages", "true"}});
    Stream stamped(
        info, {{"smoother", sm.smoother}, {"lookahead", sm.lookahead}, {"post-messages", "true"}});
    for (int i = 0; i < n; ++i) {
        GstBuffer* b = make_frame(info, seq.images[i]);  // no timestamps at all
        fail_unless(!GST_BUFFER_PTS_IS_VALID(b) && !GST_BUFFER_DURATION_IS_VALID(b));
        fail_unless_equals_int(bare.push_buffer(b), GST_FLOW_OK);
        stamped.push(seq.images[i], i);
    }
    std::vector<GstBuffer*> out = bare.finish(), ref = stamped.finish();
    fail_unless_equals_int(out.size(), n);
    for (int i = 0; i < n; ++i) {
        fail_unless(!GST_BUFFER_PTS_IS_VALID(out[i]) && !GST_BUFFER_DURATION_IS_VALID(out[i]),
                    "output %d gained a timestamp", i);
        fail_unless(frames_identical(out[i], ref[i], info),
                    "frame %d differs from the timestamped run", i);
    }
    const auto m = bare.motions(), mr = stamped.motions();
    fail_unless_equals_int(m.size(), n);
    for (int i = 0; i < n; ++i) {
        fail_unless_equals_uint64(m[i].timestamp, GST_CLOCK_TIME_NONE);
        fail_unless(m[i].analysed == (i > 0), "frame %d: analysed %d", i, m[i].analysed);
        fail_unless(m[i].correction_x == mr[i].correction_x &&
                    m[i].correction_y == mr[i].correction_y);
    }
    unref_all(out);
    unref_all(ref);
    fail_unless_equals_int(bare.count(GST_MESSAGE_ERROR), 0);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 6. A one-frame stream: the frame comes out unchanged at EOS (or at once).

GST_START_TEST(test_one_frame_stream) {
    const SmootherCase& sm = kSmoothers[__i__];
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_NV12, 160, 120);
    const Shaky seq = shaky({160, 120}, 1, true);
    Stream s(info, {{"border", "black"},
                    {"crop-budget", "0"},
                    {"smoother", sm.smoother},
                    {"lookahead", sm.lookahead},
                    {"post-messages", "true"}});
    Timeline t;
    watch_src(s.element(), &t);
    s.push(seq.images[0], 0);
    std::vector<GstBuffer*> out = s.pull_all();
    fail_unless_equals_int(out.size(), sm.held ? 0 : 1);
    std::vector<GstBuffer*> rest = s.finish();
    out.insert(out.end(), rest.begin(), rest.end());
    fail_unless_equals_int(out.size(), 1);
    GstBuffer* in = make_frame(info, seq.images[0]);
    fail_unless(frames_identical(in, out[0], info));
    gst_buffer_unref(in);
    fail_unless_equals_uint64(GST_BUFFER_PTS(out[0]), 0);
    unref_all(out);
    const auto m = s.motions();
    fail_unless_equals_int(m.size(), 1);
    fail_unless(!m[0].analysed && m[0].correction().is_identity());
    fail_unless(!t.entries.back().is_buffer && t.entries.back().event == GST_EVENT_EOS);
    fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 7. An empty stream: EOS only, after caps or even before any caps.

GST_START_TEST(test_empty_stream) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, 160, 120);
    {
        Stream s(info,
                 {{"smoother", "moving-average"}, {"lookahead", "3"}, {"post-messages", "true"}});
        std::vector<GstBuffer*> out = s.finish();
        fail_unless_equals_int(out.size(), 0);
        bool eos = false;
        while (GstEvent* e = gst_harness_try_pull_event(s.harness())) {
            eos = eos || GST_EVENT_TYPE(e) == GST_EVENT_EOS;
            gst_event_unref(e);
        }
        fail_unless(eos, "EOS not forwarded");
        fail_unless_equals_int(s.motions().size(), 0);
        fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
        fail_unless_equals_int(s.count(GST_MESSAGE_WARNING), 0);
    }
    {
        // No caps at all: stream-start, segment, EOS.
        GstHarness* h = gst_harness_new("disstab");
        GstBus* bus = gst_bus_new();
        gst_element_set_bus(h->element, bus);
        fail_unless(gst_harness_push_event(h, gst_event_new_stream_start("empty")));
        GstSegment segment;
        gst_segment_init(&segment, GST_FORMAT_TIME);
        fail_unless(gst_harness_push_event(h, gst_event_new_segment(&segment)));
        fail_unless(gst_harness_push_event(h, gst_event_new_eos()));
        fail_unless(gst_harness_try_pull(h) == nullptr);
        bool eos = false;
        while (GstEvent* e = gst_harness_try_pull_event(h)) {
            eos = eos || GST_EVENT_TYPE(e) == GST_EVENT_EOS;
            gst_event_unref(e);
        }
        fail_unless(eos, "EOS not forwarded without caps");
        int errors = 0;
        while (GstMessage* m = gst_bus_pop(bus)) {
            errors += GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR;
            gst_message_unref(m);
        }
        fail_unless_equals_int(errors, 0);
        gst_element_set_bus(h->element, nullptr);
        gst_object_unref(bus);
        gst_harness_teardown(h);
    }
}
GST_END_TEST;

static Suite* lifecycle_suite(void) {
    Suite* s = suite_create("disstab-lifecycle");
    TCase* tc = tcase_create("lifecycle");
    suite_add_tcase(s, tc);
    tcase_add_test(tc, test_state_cycles);
    tcase_add_loop_test(tc, test_eos_drains_held_frames, 0, G_N_ELEMENTS(kSmoothers));
    tcase_add_test(tc, test_flushing_seek_no_stale_output);
    tcase_add_test(tc, test_caps_renegotiation);
    tcase_add_loop_test(tc, test_no_timestamps, 0, G_N_ELEMENTS(kSmoothers));
    tcase_add_loop_test(tc, test_one_frame_stream, 0, G_N_ELEMENTS(kSmoothers));
    tcase_add_test(tc, test_empty_stream);
    return s;
}

GST_CHECK_MAIN(lifecycle);
