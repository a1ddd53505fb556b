// Frames lost before the element (upstream drops, a decoder skipping, the
// network) or by the element's own QoS handling must restart the camera
// path (Stabilizer::discontinuity()) instead of being measured as one huge
// motion across the gap: the first frame after the gap is not analysed,
// its correction is the identity, and analysis resumes on the next one.

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "element_harness.hpp"

using namespace element_test;

/// A camera panning 5 px/frame with some shake: across a gap of six frames
/// the content moves ~30 px, beyond what most estimators reach.
static Shaky panning(cv::Size size, int count) {
    disstab::synth::SyntheticScene scene(size, 11, false, 0.8);
    disstab::synth::ShakeProfile profile;
    profile.jitter_px = 2.0;
    profile.jitter_deg = 0.2;
    profile.pan_px_per_frame = {5.0, 0.0};
    profile.seed = 7;
    Shaky s;
    s.poses = disstab::synth::camera_path(profile, count);
    for (int i = 0; i < count; ++i) s.images.push_back(scene.render(s.poses[i], i));
    return s;
}

struct GapCase {
    const char* smoother;
    const char* lookahead;
};
static const GapCase kCases[] = {{"kalman", "0"}, {"moving-average", "3"}};

static double max_correction(const std::vector<Motion>& m) {
    double worst = 0;
    for (const Motion& x : m) worst = std::max(worst, x.correction_shift());
    return worst;
}

/// The largest correction of the same frames without any loss. The causal
/// Kalman filter lags a pan by tens of pixels by design (smoothing.md), so
/// an absolute bound would test the smoother, not the gap: a gap must not
/// make the correction larger than the uninterrupted stream's.
static double uninterrupted_max_correction(const GapCase& c, const GstVideoInfo& info,
                                           const Shaky& seq) {
    Stream s(info,
             {{"smoother", c.smoother}, {"lookahead", c.lookahead}, {"post-messages", "true"}});
    s.push_all(seq.images);
    std::vector<GstBuffer*> out = s.finish();
    fail_unless_equals_int(out.size(), seq.images.size());
    unref_all(out);
    return max_correction(s.motions());
}

/// Frames `skip_from`..`skip_to` never reach the element (lost upstream):
/// the PTS jumps by six frame durations.
GST_START_TEST(test_pts_gap_restarts_path) {
    const GapCase& c = kCases[__i__];
    const int n = 30, skip_from = 10, skip_to = 14;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = panning({320, 240}, n);
    Stream s(info,
             {{"smoother", c.smoother}, {"lookahead", c.lookahead}, {"post-messages", "true"}});
    std::vector<int> pushed;
    for (int i = 0; i < n; ++i) {
        if (i >= skip_from && i <= skip_to) continue;
        s.push(seq.images[i], i);
        pushed.push_back(i);
    }
    std::vector<GstBuffer*> out = s.finish();
    fail_unless_equals_int(out.size(), pushed.size());
    for (size_t k = 0; k < out.size(); ++k)
        fail_unless_equals_uint64(GST_BUFFER_PTS(out[k]), frame_pts(pushed[k]));
    unref_all(out);

    const auto m = s.motions();
    fail_unless_equals_int(m.size(), pushed.size());
    const size_t after = skip_from;  // index of frame 15 among the outputs
    fail_unless_equals_uint64(m[after].timestamp, frame_pts(skip_to + 1));
    fail_unless(m[after - 1].analysed, "frame before the gap not analysed");
    fail_unless(!m[after].analysed,
                "frame %d after the gap analysed across it (dx %.1f px, confidence %.2f)",
                skip_to + 1, m[after].dx, m[after].confidence);
    fail_unless(m[after].correction().is_identity(), "frame after the gap corrected by %.1f px",
                m[after].correction_shift());
    fail_unless(m[after].path_x == 0.0 && m[after].path_y == 0.0, "path not restarted at the gap");
    for (size_t k = after + 1; k < m.size(); ++k)
        fail_unless(m[k].analysed, "frame %d: not analysing after the gap", int(k));
    // The held frames before the gap kept their path: the pan is followed
    // up to the gap, and nothing swings by the 30 px the gap hides.
    fail_unless(m[after - 1].path_x > 5.0 * (skip_from - 2), "path before the gap %.1f px",
                m[after - 1].path_x);
    const double bound = uninterrupted_max_correction(c, info, seq) + 2.0;
    fail_unless(max_correction(m) < bound, "correction of %.1f px (%.1f px without the gap)",
                max_correction(m), bound - 2.0);
    fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
}
GST_END_TEST;

/// One lost frame (a gap of two durations) is a gap too; timestamps off by
/// less than half a frame (jittery capture) are not.
GST_START_TEST(test_gap_threshold) {
    const int n = 16;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n);
    const GstClockTime dur = frame_pts(1);
    {
        Stream s(info, {{"post-messages", "true"}});
        for (int i = 0; i < n; ++i) {
            GstBuffer* b = s.frame(seq.images[i], i);
            // +-0.2 frame of capture jitter: spacing between 0.6 and 1.4
            // frame durations.
            const double jitter = (i % 2 ? 0.2 : -0.2);
            if (i > 0) GST_BUFFER_PTS(b) = GstClockTime(double(frame_pts(i)) + jitter * dur);
            fail_unless_equals_int(s.push_buffer(b), GST_FLOW_OK);
        }
        std::vector<GstBuffer*> out = s.finish();
        fail_unless_equals_int(out.size(), n);
        unref_all(out);
        const auto m = s.motions();
        for (int i = 1; i < n; ++i)
            fail_unless(m[i].analysed, "jittery timestamps restarted the path at %d", i);
    }
    {
        Stream s(info, {{"post-messages", "true"}});
        for (int i = 0; i < n; ++i)
            if (i != 8) s.push(seq.images[i], i);
        std::vector<GstBuffer*> out = s.finish();
        fail_unless_equals_int(out.size(), n - 1);
        unref_all(out);
        const auto m = s.motions();
        fail_unless(m[7].analysed);
        fail_unless(!m[8].analysed,
                    "one lost frame (PTS step of two frames) was not taken as a gap");
        fail_unless(m[9].analysed);
    }
    {
        // Timestamps going back (a new segment without a flush, a looping
        // source) restart the path too.
        Stream s(info, {{"post-messages", "true"}});
        for (int i = 0; i < 8; ++i) s.push(seq.images[i], i);
        for (int i = 8; i < n; ++i) s.push(seq.images[i], i - 8);
        std::vector<GstBuffer*> out = s.finish();
        fail_unless_equals_int(out.size(), n);
        unref_all(out);
        const auto m = s.motions();
        fail_unless(!m[8].analysed, "PTS going back was not taken as a gap");
        fail_unless(m[9].analysed);
    }
}
GST_END_TEST;

/// Without a frame rate (0/1: variable) the element cannot tell a gap from
/// a slow frame: no restart from timestamps alone.
GST_START_TEST(test_variable_framerate_no_gap_detection) {
    const int n = 16;
    GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    GST_VIDEO_INFO_FPS_N(&info) = 0;
    GST_VIDEO_INFO_FPS_D(&info) = 1;
    const Shaky seq = shaky({320, 240}, n);
    Stream s(info, {{"post-messages", "true"}});
    for (int i = 0; i < n; ++i)
        if (i != 8) s.push(seq.images[i], i);
    std::vector<GstBuffer*> out = s.finish();
    fail_unless_equals_int(out.size(), n - 1);
    unref_all(out);
    const auto m = s.motions();
    for (size_t i = 1; i < m.size(); ++i) fail_unless(m[i].analysed);
}
GST_END_TEST;

/// QoS: the base class drops late frames before the element sees them
/// (GstBaseTransform's submit_input_buffer leaves nothing queued). The next
/// frame that gets through must restart the path; the frame rate is
/// unknown here so the timestamps cannot tell.
GST_START_TEST(test_qos_drop_restarts_path) {
    const GapCase& c = kCases[__i__];
    const int n = 30, late_until = 14;
    GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    GST_VIDEO_INFO_FPS_N(&info) = 0;
    GST_VIDEO_INFO_FPS_D(&info) = 1;
    const Shaky seq = panning({320, 240}, n);
    Stream s(info,
             {{"smoother", c.smoother}, {"lookahead", c.lookahead}, {"post-messages", "true"}});
    for (int i = 0; i < 10; ++i) s.push(seq.images[i], i);
    // Downstream says: everything up to frame 14's running time is too late.
    fail_unless(gst_harness_push_upstream_event(
        s.harness(), gst_event_new_qos(GST_QOS_TYPE_UNDERFLOW, 1.5, 0, frame_pts(late_until))));
    for (int i = 10; i < n; ++i) s.push(seq.images[i], i);
    std::vector<GstBuffer*> out = s.finish();
    const int expected = n - (late_until - 10 + 1);
    fail_unless_equals_int(out.size(), expected);
    fail_unless_equals_uint64(GST_BUFFER_PTS(out[10]), frame_pts(late_until + 1));
    unref_all(out);
    fail_unless_equals_int(s.count(GST_MESSAGE_QOS), late_until - 10 + 1);

    const auto m = s.motions();
    fail_unless_equals_int(m.size(), expected);
    fail_unless(m[9].analysed);
    fail_unless(!m[10].analysed,
                "frame after the QoS drop analysed across it (dx %.1f px, confidence %.2f)",
                m[10].dx, m[10].confidence);
    fail_unless(m[10].correction().is_identity());
    for (int k = 11; k < expected; ++k)
        fail_unless(m[k].analysed, "frame %d: not analysing after the drop", k);
    const double bound = uninterrupted_max_correction(c, info, seq) + 2.0;
    fail_unless(max_correction(m) < bound, "correction of %.1f px (%.1f px without the drop)",
                max_correction(m), bound - 2.0);
}
GST_END_TEST;

/// A GAP event (upstream says: nothing for this time) restarts the path
/// at the next frame, also when the frame rate is unknown; the frames
/// before it keep theirs.
GST_START_TEST(test_gap_event_restarts_path) {
    const int n = 20;
    GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    GST_VIDEO_INFO_FPS_N(&info) = 0;
    GST_VIDEO_INFO_FPS_D(&info) = 1;
    const Shaky seq = panning({320, 240}, n);
    Stream s(info, {{"post-messages", "true"}});
    for (int i = 0; i < 8; ++i) s.push(seq.images[i], i);
    fail_unless(gst_harness_push_event(s.harness(), gst_event_new_gap(frame_pts(8), frame_pts(4))));
    for (int i = 12; i < n; ++i) s.push(seq.images[i], i);
    std::vector<GstBuffer*> out = s.finish();
    fail_unless_equals_int(out.size(), n - 4);
    unref_all(out);
    const auto m = s.motions();
    fail_unless_equals_int(m.size(), n - 4);
    for (int k = 1; k < 8; ++k)
        fail_unless(m[k].analysed, "frame %d before the GAP event not analysed", k);
    fail_unless(!m[8].analysed, "frame after the GAP event analysed across it (dx %.1f px)",
                m[8].dx);
    fail_unless(m[8].correction().is_identity());
    for (int k = 9; k < n - 4; ++k)
        fail_unless(m[k].analysed, "frame %d: not analysing after the GAP event", k);
}
GST_END_TEST;

static GstPadProbeReturn record_order(GstPad*, GstPadProbeInfo* info, gpointer data) {
    std::string* order = static_cast<std::string*>(data);
    if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER)
        *order += 'B';
    else if (GST_EVENT_TYPE(GST_PAD_PROBE_INFO_EVENT(info)) == GST_EVENT_GAP)
        *order += 'G';
    return GST_PAD_PROBE_OK;
}

/// With frames held for the look-ahead, a GAP event finishes them: they
/// go out before the event (not overtaken by it), with the path they had.
GST_START_TEST(test_gap_event_releases_held_frames) {
    const int n = 14;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = panning({320, 240}, n);
    Stream s(info, {{"smoother", "moving-average"}, {"lookahead", "3"}, {"post-messages", "true"}});
    std::string order;
    GstPad* src = gst_element_get_static_pad(s.element(), "src");
    gst_pad_add_probe(
        src, GstPadProbeType(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
        record_order, &order, nullptr);
    gst_object_unref(src);
    for (int i = 0; i < 8; ++i) s.push(seq.images[i], i);
    std::vector<GstBuffer*> early = s.pull_all();
    fail_unless_equals_int(early.size(), 5);
    unref_all(early);
    fail_unless(gst_harness_push_event(s.harness(), gst_event_new_gap(frame_pts(8), frame_pts(2))));
    std::vector<GstBuffer*> held = s.pull_all();
    fail_unless_equals_int(held.size(), 3);
    for (int k = 0; k < 3; ++k)
        fail_unless_equals_uint64(GST_BUFFER_PTS(held[k]), frame_pts(5 + k));
    unref_all(held);
    fail_unless(order == "BBBBBBBBG", "order at the src pad: %s", order.c_str());
    for (int i = 10; i < n; ++i) s.push(seq.images[i], i);
    std::vector<GstBuffer*> rest = s.finish();
    fail_unless_equals_int(rest.size(), n - 10);
    unref_all(rest);
    const auto m = s.motions();
    fail_unless_equals_int(m.size(), n - 2);
    for (int k = 1; k < 8; ++k) fail_unless(m[k].analysed, "held frame %d lost its path", k);
    fail_unless(m[7].path_x > 20.0, "path of the last held frame %.1f px", m[7].path_x);
    fail_unless(!m[8].analysed, "frame after the GAP event analysed across it");
}
GST_END_TEST;

static Suite* gaps_suite(void) {
    Suite* s = suite_create("disstab-gaps");
    TCase* tc = tcase_create("gaps");
    suite_add_tcase(s, tc);
    tcase_add_loop_test(tc, test_pts_gap_restarts_path, 0, G_N_ELEMENTS(kCases));
    tcase_add_test(tc, test_gap_threshold);
    tcase_add_test(tc, test_variable_framerate_no_gap_detection);
    tcase_add_loop_test(tc, test_qos_drop_restarts_path, 0, G_N_ELEMENTS(kCases));
    tcase_add_test(tc, test_gap_event_restarts_path);
    tcase_add_test(tc, test_gap_event_releases_held_frames);
    return s;
}

GST_CHECK_MAIN(gaps);
