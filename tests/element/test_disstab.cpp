// Element tests for disstab: GstHarness around the element, frames from the
// core's synthetic scene (known camera poses), checks on output pixels,
// buffer metadata, bus messages, queries and properties.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "disstab/config.hpp"
#include "disstab/factory.hpp"
#include "disstab/recommended_config.hpp"
#include "disstab/rigid_transform.hpp"
#include "disstab/stabilizer.hpp"
#include "io/transform_log.hpp"
#include "synthetic/synthetic_scene.hpp"
#include "warp/zoom_policy.hpp"

// Last: it pulls in check.h, whose macros (fail, ...) clash with the C++
// library.
#include "element_harness.hpp"

using namespace element_test;
namespace synth = disstab::synth;
using disstab::RigidTransform;

static const GstVideoFormat kFormats[] = {
    GST_VIDEO_FORMAT_I420, GST_VIDEO_FORMAT_NV12, GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_RGBA,
    GST_VIDEO_FORMAT_BGRA, GST_VIDEO_FORMAT_RGBx, GST_VIDEO_FORMAT_BGRx,
};

// ---------------------------------------------------------------------------
// Fixtures

// Stream, Motion, Shaky and unref_all come from element_harness.hpp.

static bool near(const RigidTransform& a, const RigidTransform& b, double tol) {
    return std::abs(a.dx_px - b.dx_px) <= tol && std::abs(a.dy_px - b.dy_px) <= tol &&
           std::abs(a.angle_rad - b.angle_rad) <= tol;
}

// ---------------------------------------------------------------------------
// Pixel-based measurement of the camera path of a frame sequence, independent
// of the element's estimator: corners + pyramidal Lucas-Kanade + a RANSAC
// similarity fit, on the centre of the frame (away from warp borders).

static bool register_pair(const cv::Mat& prev, const cv::Mat& curr, RigidTransform* motion,
                          double* scale = nullptr) {
    const int inset_x = prev.cols / 8, inset_y = prev.rows / 8;
    cv::Mat mask = cv::Mat::zeros(prev.size(), CV_8UC1);
    mask(cv::Rect(inset_x, inset_y, prev.cols - 2 * inset_x, prev.rows - 2 * inset_y)).setTo(255);
    std::vector<cv::Point2f> p0, p1;
    cv::goodFeaturesToTrack(prev, p0, 400, 0.01, 8, mask);
    if (p0.size() < 20) return false;
    std::vector<uchar> status;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(prev, curr, p0, p1, status, err, cv::Size(21, 21), 3);
    std::vector<cv::Point2f> a, b;
    for (size_t i = 0; i < p0.size(); ++i)
        if (status[i]) {
            a.push_back(p0[i]);
            b.push_back(p1[i]);
        }
    if (a.size() < 20) return false;
    const cv::Mat m = cv::estimateAffinePartial2D(a, b, cv::noArray(), cv::RANSAC, 1.0);
    if (m.empty()) return false;
    // To the disstab convention: rotation about the frame centre, then shift.
    const cv::Point2d c = disstab::frame_centre(prev.size());
    const double a00 = m.at<double>(0, 0), a10 = m.at<double>(1, 0);
    const double cx = a00 * c.x + m.at<double>(0, 1) * c.y + m.at<double>(0, 2);
    const double cy = a10 * c.x + m.at<double>(1, 1) * c.y + m.at<double>(1, 2);
    *motion = {cx - c.x, cy - c.y, std::atan2(a10, a00)};
    if (scale) *scale = std::hypot(a00, a10);
    return true;
}

/// Accumulated camera path; counts the pairs that could not be registered.
static std::vector<RigidTransform> measure_path(const std::vector<cv::Mat>& frames, int* failures) {
    std::vector<RigidTransform> path(1);
    *failures = 0;
    for (size_t i = 1; i < frames.size(); ++i) {
        RigidTransform m;
        if (!register_pair(frames[i - 1], frames[i], &m)) ++*failures;
        path.push_back(disstab::compose(m, path.back()));
    }
    return path;
}

/// RMS of (x - centred moving average of x) over frames first..end: the
/// high-frequency part of a path.
static double high_freq_rms(const std::vector<double>& x, int first, int half_window = 4) {
    double sum = 0;
    int n = 0;
    for (int i = std::max(first, half_window); i + half_window < int(x.size()); ++i) {
        double mean = 0;
        for (int k = -half_window; k <= half_window; ++k) mean += x[i + k];
        mean /= 2 * half_window + 1;
        sum += (x[i] - mean) * (x[i] - mean);
        ++n;
    }
    return n ? std::sqrt(sum / n) : 0.0;
}

struct Jitter {
    double translation_px;  // RMS over x and y
    double rotation_deg;
};

static Jitter high_freq_jitter(const std::vector<RigidTransform>& path, int first) {
    std::vector<double> x, y, a;
    for (const auto& p : path) {
        x.push_back(p.dx_px);
        y.push_back(p.dy_px);
        a.push_back(disstab::deg_from_rad(p.angle_rad));
    }
    const double rx = high_freq_rms(x, first), ry = high_freq_rms(y, first);
    return {std::sqrt((rx * rx + ry * ry) / 2), high_freq_rms(a, first)};
}

/// High-frequency jitter of the known camera path, and of the input and the
/// output frames as measured on their pixels, from frame `first` on.
struct JitterReport {
    Jitter truth, in, out;
    double translation_reduction() const { return in.translation_px / out.translation_px; }
    double rotation_reduction() const { return in.rotation_deg / out.rotation_deg; }
};

/// Unrefs `out`. Fails when the pixel measurement cannot register a pair, or
/// does not see the known shake on the input.
static JitterReport measure_stabilization(const Shaky& seq, std::vector<GstBuffer*>& out,
                                          const GstVideoInfo& info, int first) {
    fail_unless_equals_int(out.size(), seq.images.size());
    std::vector<cv::Mat> in_luma, out_luma;
    for (size_t i = 0; i < out.size(); ++i) {
        GstBuffer* in = make_frame(info, seq.images[i]);
        in_luma.push_back(luma_of(in, info));
        gst_buffer_unref(in);
        out_luma.push_back(luma_of(out[i], info));
    }
    unref_all(out);

    int in_failures = 0, out_failures = 0;
    const auto in_path = measure_path(in_luma, &in_failures);
    const auto out_path = measure_path(out_luma, &out_failures);
    fail_unless(in_failures == 0 && out_failures == 0,
                "registration failed on %d input / %d output pairs", in_failures, out_failures);

    JitterReport r{high_freq_jitter(seq.poses, first), high_freq_jitter(in_path, first),
                   high_freq_jitter(out_path, first)};
    GST_INFO("HF jitter: truth %.3f px %.3f deg, input %.3f px %.3f deg, output %.3f px %.3f deg",
             r.truth.translation_px, r.truth.rotation_deg, r.in.translation_px, r.in.rotation_deg,
             r.out.translation_px, r.out.rotation_deg);
    // The measurement itself must see the known shake on the input.
    fail_unless(
        std::abs(r.in.translation_px - r.truth.translation_px) < 0.2 * r.truth.translation_px,
        "measurement broken: input %.3f px vs truth %.3f px", r.in.translation_px,
        r.truth.translation_px);
    return r;
}

static void print_jitter(const char* test, const JitterReport& r) {
    printf(
        "%s: HF jitter truth %.3f px %.3f deg | input %.3f px %.3f deg | "
        "output %.3f px %.3f deg | reduction %.2fx translation, %.2fx rotation\n",
        test, r.truth.translation_px, r.truth.rotation_deg, r.in.translation_px, r.in.rotation_deg,
        r.out.translation_px, r.out.rotation_deg, r.translation_reduction(),
        r.rotation_reduction());
}

// ---------------------------------------------------------------------------
// 1. Negotiation and buffer metadata, every format.

GST_START_TEST(test_formats_negotiate) {
    const GstVideoFormat format = kFormats[__i__];
    GST_INFO("format %s", gst_video_format_to_string(format));
    const GstVideoInfo info = video_info(format, 320, 240);
    Stream run(info, {});
    const Shaky seq = shaky({320, 240}, 5, true);
    run.push_all(seq.images);
    std::vector<GstBuffer*> out = run.finish();

    fail_unless_equals_int(out.size(), 5);
    GstCaps* in_caps = gst_video_info_to_caps(&info);
    GstCaps* out_caps = gst_pad_get_current_caps(run.harness()->sinkpad);
    fail_unless(out_caps != nullptr);
    if (!gst_caps_is_equal(in_caps, out_caps)) {
        gchar *a = gst_caps_to_string(in_caps), *b = gst_caps_to_string(out_caps);
        fail("caps changed: %s -> %s", a, b);
        g_free(a);
        g_free(b);
    }
    gst_caps_unref(in_caps);
    gst_caps_unref(out_caps);

    for (size_t i = 0; i < out.size(); ++i) {
        GstBuffer* expected = gst_buffer_new();
        stamp(expected, i);
        fail_unless_equals_uint64(GST_BUFFER_PTS(out[i]), GST_BUFFER_PTS(expected));
        fail_unless_equals_uint64(GST_BUFFER_DURATION(out[i]), GST_BUFFER_DURATION(expected));
        fail_unless_equals_uint64(GST_BUFFER_OFFSET(out[i]), GST_BUFFER_OFFSET(expected));
        fail_unless_equals_uint64(GST_BUFFER_OFFSET_END(out[i]), GST_BUFFER_OFFSET_END(expected));
        fail_unless(gst_buffer_get_size(out[i]) >= GST_VIDEO_INFO_SIZE(&info));
        gst_buffer_unref(expected);
    }

    // EOS is forwarded after the frames.
    bool saw_eos = false;
    while (GstEvent* e = gst_harness_try_pull_event(run.harness())) {
        saw_eos = saw_eos || GST_EVENT_TYPE(e) == GST_EVENT_EOS;
        gst_event_unref(e);
    }
    fail_unless(saw_eos, "EOS not forwarded");
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 2. A still camera: identical frames come out byte-identical, every format.

GST_START_TEST(test_identical_frames_unchanged) {
    const GstVideoFormat format = kFormats[__i__];
    GST_INFO("format %s", gst_video_format_to_string(format));
    const GstVideoInfo info = video_info(format, 320, 240);
    const cv::Mat image = synth::textured_colour_image({320, 240}, 3);
    Stream run(info, {{"border", "black"}, {"crop-budget", "0"}, {"post-messages", "true"}});
    for (int i = 0; i < 10; ++i) run.push(image, i);
    std::vector<GstBuffer*> out = run.finish();

    fail_unless_equals_int(out.size(), 10);
    GstBuffer* reference = make_frame(info, image);
    for (size_t i = 0; i < out.size(); ++i)
        fail_unless(frames_identical(out[i], reference, info),
                    "frame %zu of a still camera changed", i);
    gst_buffer_unref(reference);

    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), 10);
    // The estimate on identical frames is ~1e-6 px, not exactly 0: the pixels
    // above are what must not change; the correction only has to be tiny.
    for (const auto& m : motions)
        fail_unless(near(m.correction(), RigidTransform{}, 1e-3),
                    "correction (%g, %g, %g) for a still camera", m.correction().dx_px,
                    m.correction().dy_px, m.correction().angle_rad);
    unref_all(out);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 3. Shaky footage: the high-frequency jitter of the OUTPUT pixels, measured
// by an independent registration, is at least 3x smaller than the input's.

GST_START_TEST(test_shaky_sequence_is_stabilized) {
    const int n = 60;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, 640, 480);
    const Shaky seq = shaky({640, 480}, n, false, 4.0, 0.5);
    Stream run(info, {});
    run.push_all(seq.images);
    std::vector<GstBuffer*> out = run.finish();
    fail_unless_equals_int(out.size(), n);

    const int first = 10;  // let the smoother settle
    const JitterReport r = measure_stabilization(seq, out, info, first);
    print_jitter("test_shaky_sequence_is_stabilized", r);
    fail_unless(r.translation_reduction() >= 3.0,
                "translation jitter reduced only %.2fx (input %.3f px, output %.3f px)",
                r.translation_reduction(), r.in.translation_px, r.out.translation_px);
    fail_unless(r.rotation_reduction() >= 2.0,
                "rotation jitter reduced only %.2fx (input %.3f deg, output %.3f deg)",
                r.rotation_reduction(), r.in.rotation_deg, r.out.rotation_deg);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 4. Motion messages: all fields, timestamps, and the estimate vs the truth,
// for each dense flow of method=kmeans (the default method).

const char* const kKMeansFlows[] = {"farneback", "dis", "dis-fine", "dis-sparse"};

GST_START_TEST(test_motion_messages) {
    const int n = 30;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 640, 480);
    const Shaky seq = shaky({640, 480}, n, false);
    Stream run(info, {{"post-messages", "true"}, {"kmeans-flow", kKMeansFlows[__i__]}});
    run.push_all(seq.images);
    std::vector<GstBuffer*> out = run.finish();
    fail_unless_equals_int(out.size(), n);

    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), n);
    fail_unless(!motions[0].analysed, "the first frame cannot have a motion");
    int good = 0;
    double worst_t = 0, worst_a = 0;
    for (int i = 0; i < n; ++i) {
        const Motion& m = motions[i];
        fail_unless_equals_uint64(m.timestamp, GST_BUFFER_PTS(out[i]));
        fail_unless_equals_uint64(m.running_time, GST_BUFFER_PTS(out[i]));  // segment from 0
        fail_unless_equals_uint64(m.stream_time, GST_BUFFER_PTS(out[i]));
        fail_unless(m.confidence >= 0.0 && m.confidence <= 1.0, "confidence %f", m.confidence);
        // Fields belong together: path accumulates motion, correction takes
        // the path onto the smoothed path.
        const RigidTransform motion{m.dx, m.dy, disstab::rad_from_deg(m.dtheta)};
        const RigidTransform prev_path = i > 0 ? motions[i - 1].path() : RigidTransform{};
        if (i > 0) {
            fail_unless(m.analysed, "frame %d not analysed", i);
            fail_unless(near(m.path(), disstab::compose(motion, prev_path), 1e-6),
                        "frame %d: path-* != path o motion", i);
        }
        fail_unless(near(disstab::compose(m.correction(), m.path()), m.smoothed(), 1e-6),
                    "frame %d: correction o path != smoothed", i);
        if (i == 0) continue;

        const RigidTransform truth = synth::motion_between(seq.poses[i - 1], seq.poses[i]);
        const double et = std::max(std::abs(m.dx - truth.dx_px), std::abs(m.dy - truth.dy_px));
        const double ea = std::abs(m.dtheta - disstab::deg_from_rad(truth.angle_rad));
        worst_t = std::max(worst_t, et);
        worst_a = std::max(worst_a, ea);
        if (et <= 0.25 && ea <= 0.1) ++good;
        GST_DEBUG(
            "frame %d: estimate (%.3f, %.3f, %.3f deg) truth (%.3f, %.3f, %.3f deg) conf %.2f", i,
            m.dx, m.dy, m.dtheta, truth.dx_px, truth.dy_px, disstab::deg_from_rad(truth.angle_rad),
            m.confidence);
    }
    printf(
        "test_motion_messages kmeans-flow=%s: %d/%d frames within 0.25 px / 0.1 deg (worst %.3f "
        "px, %.3f deg)\n",
        kKMeansFlows[__i__], good, n - 1, worst_t, worst_a);
    fail_unless(good >= int(0.9 * (n - 1)),
                "only %d of %d motions within 0.25 px / 0.1 deg (worst %.3f px, %.3f deg)", good,
                n - 1, worst_t, worst_a);
    unref_all(out);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// Every plane is warped with the reported correction, with the plane's own
// subsampling and black: compare with the core compensator applied to the
// input planes as the test (not the element) describes them.

GST_START_TEST(test_every_plane_warped) {
    const GstVideoFormat format = kFormats[__i__];
    GST_INFO("format %s", gst_video_format_to_string(format));
    const int n = 8;
    const GstVideoInfo info = video_info(format, 320, 240);
    const Shaky seq = shaky({320, 240}, n, true, 6.0, 1.0);
    Stream run(info, {{"border", "black"}, {"crop-budget", "0"}, {"post-messages", "true"}});
    run.push_all(seq.images);
    std::vector<GstBuffer*> out = run.finish();
    fail_unless_equals_int(out.size(), n);
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), n);

    const auto compensator = disstab::make_compensator(disstab::StabilizerConfig{});
    const std::vector<PlaneSpec> specs = plane_specs(format);
    int warped = 0;
    for (int i = 0; i < n; ++i) {
        GstBuffer* in = make_frame(info, seq.images[i]);
        const auto in_planes = planes_of(in, info);
        const auto out_planes = planes_of(out[i], info);
        gst_buffer_unref(in);
        fail_unless_equals_int(out_planes.size(), specs.size());
        if (motions[i].correction().is_identity()) {
            for (size_t p = 0; p < specs.size(); ++p)
                fail_unless_equals_int(count_different(in_planes[p], out_planes[p]), 0);
            continue;
        }
        ++warped;
        for (size_t p = 0; p < specs.size(); ++p) {
            cv::Mat expected(in_planes[p].size(), in_planes[p].type());
            compensator->warp_plane(in_planes[p], expected, motions[i].correction(), {320, 240},
                                    {specs[p].subsample, specs[p].subsample}, specs[p].black);
            const int bad = count_different(expected, out_planes[p]);
            const double allowed = 1e-3 * expected.total() * expected.channels();
            fail_unless(
                bad <= allowed,
                "frame %d plane %zu: %d bytes differ from the expected warp (max diff %.0f)", i, p,
                bad, max_difference(expected, out_planes[p]));
            // ...and the check has teeth: the warp did change the plane.
            fail_unless(count_different(in_planes[p], out_planes[p]) > allowed,
                        "frame %d plane %zu not warped", i, p);
        }
    }
    fail_unless(warped >= n / 2, "only %d of %d frames had a correction", warped, n);
    unref_all(out);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// Limits and compensation modes, on pixels.

GST_START_TEST(test_correction_limits) {
    const int n = 30;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n, false, 6.0, 1.0);
    Stream run(info, {{"border", "black"},
                      {"crop-budget", "0"},
                      {"post-messages", "true"},
                      {"max-shift-x", "1.5"},
                      {"max-shift-y", "1.0"},
                      {"max-angle", "0.1"}});
    run.push_all(seq.images);
    std::vector<GstBuffer*> out = run.finish();
    fail_unless_equals_int(out.size(), n);
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), n);
    const auto compensator = disstab::make_compensator(disstab::StabilizerConfig{});
    int limited = 0;
    for (int i = 0; i < n; ++i) {
        const RigidTransform c = motions[i].correction();
        fail_unless(std::abs(c.dx_px) <= 1.5 + 1e-9 && std::abs(c.dy_px) <= 1.0 + 1e-9 &&
                        std::abs(disstab::deg_from_rad(c.angle_rad)) <= 0.1 + 1e-9,
                    "frame %d: correction (%.3f, %.3f, %.3f deg) beyond the limits", i, c.dx_px,
                    c.dy_px, disstab::deg_from_rad(c.angle_rad));
        limited += motions[i].limited;
        // The pixels follow the clamped correction.
        GstBuffer* in = make_frame(info, seq.images[i]);
        const auto in_planes = planes_of(in, info);
        const auto out_planes = planes_of(out[i], info);
        gst_buffer_unref(in);
        cv::Mat expected(in_planes[0].size(), in_planes[0].type());
        compensator->warp_plane(in_planes[0], expected, c, {320, 240}, {1, 1},
                                plane_specs(GST_VIDEO_FORMAT_GRAY8)[0].black);
        fail_unless(count_different(expected, out_planes[0]) <= int(1e-3 * expected.total()),
                    "frame %d: output is not the input warped by the clamped correction", i);
    }
    fail_unless(limited >= n / 3, "6 px of shake should hit 1.5 px limits often, hit %d times",
                limited);
    unref_all(out);
}
GST_END_TEST;

GST_START_TEST(test_reference_compensation) {
    // Shake about a fixed view: one reference for the whole clip, and the
    // measured path matches the truth at the end (no accumulated drift).
    const int n = 40;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n, false, 3.0, 0.3);
    Stream run(info, {{"post-messages", "true"}, {"compensation", "reference"}});
    run.push_all(seq.images);
    std::vector<GstBuffer*> out = run.finish();
    fail_unless_equals_int(out.size(), n);
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), n);
    fail_unless(motions[0].reanchored, "the first frame is the reference");
    for (int i = 1; i < n; ++i)
        fail_unless(!motions[i].reanchored, "frame %d re-anchored on a steady view", i);
    const RigidTransform truth = synth::motion_between(seq.poses[0], seq.poses[n - 1]);
    const double err = std::hypot(motions[n - 1].path().dx_px - truth.dx_px,
                                  motions[n - 1].path().dy_px - truth.dy_px);
    fail_unless(err < 0.1, "path error after %d frames: %.3f px", n, err);
    unref_all(out);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 5. Degenerate input.

GST_START_TEST(test_too_small_passes_through) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 16, 16);
    Stream run(info, {{"border", "black"}, {"crop-budget", "0"}, {"post-messages", "true"}});
    std::vector<cv::Mat> images;
    cv::RNG rng(5);
    for (int i = 0; i < 5; ++i) {
        cv::Mat m(16, 16, CV_8UC1);
        rng.fill(m, cv::RNG::UNIFORM, 0, 256);
        images.push_back(m);
    }
    run.push_all(images);
    std::vector<GstBuffer*> out = run.finish();

    fail_unless_equals_int(out.size(), 5);
    for (int i = 0; i < 5; ++i) {
        GstBuffer* in = make_frame(info, images[i]);
        fail_unless(frames_identical(in, out[i], info), "small frame %d changed", i);
        gst_buffer_unref(in);
    }
    for (const auto& m : run.motions()) fail_unless(!m.analysed && m.correction().is_identity());
    fail_unless_equals_int(run.count(GST_MESSAGE_WARNING), 1);
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
}
GST_END_TEST;

GST_START_TEST(test_black_frames) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    Stream run(info, {{"post-messages", "true"}});
    const cv::Mat black = cv::Mat::zeros(240, 320, CV_8UC1);
    for (int i = 0; i < 10; ++i) run.push(black, i);
    std::vector<GstBuffer*> out = run.finish();

    fail_unless_equals_int(out.size(), 10);
    GstBuffer* reference = make_frame(info, black);
    for (GstBuffer* b : out) fail_unless(frames_identical(reference, b, info));
    gst_buffer_unref(reference);
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), 10);
    for (const auto& m : motions) {
        fail_unless(m.confidence == 0.0, "confidence %f on a black frame", m.confidence);
        fail_unless(m.correction().is_identity());
    }
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
}
GST_END_TEST;

GST_START_TEST(test_discont_resets) {
    const int n = 20, cut = 10;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n, false);
    Stream run(info, {{"border", "black"}, {"crop-budget", "0"}, {"post-messages", "true"}});
    for (int i = 0; i < n; ++i) run.push(seq.images[i], i, i == cut);
    std::vector<GstBuffer*> out = run.finish();

    fail_unless_equals_int(out.size(), n);  // nothing is lost at the cut
    for (int i = 0; i < n; ++i) fail_unless_equals_uint64(GST_BUFFER_OFFSET(out[i]), i);
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), n);
    fail_unless(!near(motions[cut - 1].path(), RigidTransform{}, 1e-3), "no path before the cut");
    fail_unless(!motions[cut].analysed, "DISCONT frame analysed against the previous one");
    fail_unless(near(motions[cut].path(), RigidTransform{}, 0.0), "path not restarted at DISCONT");
    fail_unless(motions[cut].correction().is_identity());
    fail_unless(motions[cut + 1].analysed);
    GstBuffer* in = make_frame(info, seq.images[cut]);
    fail_unless(frames_identical(in, out[cut], info), "restarted frame was warped");
    gst_buffer_unref(in);
    unref_all(out);
}
GST_END_TEST;

GST_START_TEST(test_flush_resets) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, 12, false);
    Stream run(info, {{"post-messages", "true"}});
    for (int i = 0; i < 6; ++i) run.push(seq.images[i], i);
    fail_unless(gst_harness_push_event(run.harness(), gst_event_new_flush_start()));
    fail_unless(gst_harness_push_event(run.harness(), gst_event_new_flush_stop(TRUE)));
    GstSegment segment;
    gst_segment_init(&segment, GST_FORMAT_TIME);
    fail_unless(gst_harness_push_event(run.harness(), gst_event_new_segment(&segment)));
    for (int i = 6; i < 12; ++i) run.push(seq.images[i], i);
    std::vector<GstBuffer*> out = run.finish();

    fail_unless_equals_int(out.size(), 12);
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), 12);
    fail_unless(motions[5].analysed);
    fail_unless(!motions[6].analysed, "first frame after a flush analysed against a flushed one");
    fail_unless(near(motions[6].path(), RigidTransform{}, 0.0));
    fail_unless(motions[7].analysed);
    unref_all(out);
}
GST_END_TEST;

GST_START_TEST(test_caps_change_resets) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const GstVideoInfo bigger = video_info(GST_VIDEO_FORMAT_GRAY8, 640, 480);
    const Shaky small_seq = shaky({320, 240}, 6, false);
    const Shaky big_seq = shaky({640, 480}, 6, false);
    Stream run(info, {{"post-messages", "true"}});
    for (int i = 0; i < 6; ++i) run.push(small_seq.images[i], i);
    run.set_caps(bigger);
    for (int i = 0; i < 6; ++i) run.push(big_seq.images[i], 6 + i);
    std::vector<GstBuffer*> out = run.finish();

    fail_unless_equals_int(out.size(), 12);
    for (int i = 0; i < 12; ++i) {
        fail_unless_equals_uint64(GST_BUFFER_OFFSET(out[i]), i);
        fail_unless(gst_buffer_get_size(out[i]) >= GST_VIDEO_INFO_SIZE(i < 6 ? &info : &bigger));
    }
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), 12);
    fail_unless(motions[5].analysed);
    fail_unless(!motions[6].analysed, "first frame of the new caps analysed against the old size");
    fail_unless(near(motions[6].path(), RigidTransform{}, 0.0));
    fail_unless(motions[7].analysed, "not analysing after the caps change");
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 6. Latency: upstream's plus the smoother's look-ahead (0 for kalman).

/// What `frames` held frames add to the latency at kFpsN/kFpsD: the span of
/// that many frames, rounded up (3 frames at 30/1 are exactly 100 ms).
static GstClockTime frames_latency(int frames) {
    return gst_util_uint64_scale_ceil(guint64(frames) * GST_SECOND, kFpsD, kFpsN);
}

/// PTS, duration and offsets of `b` are those of input frame `index`.
static void check_stamped(GstBuffer* b, guint64 index, const char* what, size_t position) {
    GstBuffer* expected = gst_buffer_new();
    stamp(expected, index);
    fail_unless(GST_BUFFER_PTS(b) == GST_BUFFER_PTS(expected) &&
                    GST_BUFFER_DURATION(b) == GST_BUFFER_DURATION(expected) &&
                    GST_BUFFER_OFFSET(b) == GST_BUFFER_OFFSET(expected),
                "%s: output %zu has PTS %" GST_TIME_FORMAT " duration %" GST_TIME_FORMAT
                " offset %" G_GUINT64_FORMAT ", expected input %" G_GUINT64_FORMAT
                " (PTS %" GST_TIME_FORMAT " duration %" GST_TIME_FORMAT ")",
                what, position, GST_TIME_ARGS(GST_BUFFER_PTS(b)),
                GST_TIME_ARGS(GST_BUFFER_DURATION(b)), GST_BUFFER_OFFSET(b), index,
                GST_TIME_ARGS(GST_BUFFER_PTS(expected)),
                GST_TIME_ARGS(GST_BUFFER_DURATION(expected)));
    gst_buffer_unref(expected);
}

GST_START_TEST(test_latency_query) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, 320, 240);
    const Shaky seq = shaky({320, 240}, 3, false);
    Stream run(info, {{"smoother", "kalman"}});
    const GstClockTime upstream = 10 * GST_MSECOND;
    gst_harness_set_upstream_latency(run.harness(), upstream);
    run.push_all(seq.images);  // negotiated and configured

    disstab::StabilizerConfig config;
    config.smoother = disstab::SmootherKind::Kalman;
    const int frames = disstab::Stabilizer(config).latency_frames();
    fail_unless_equals_int(frames, 0);  // causal today; look-ahead smoothers add to it
    const GstClockTime expected = upstream + frames_latency(frames);

    fail_unless_equals_uint64(gst_harness_query_latency(run.harness()), expected);
    GstQuery* q = gst_query_new_latency();
    fail_unless(gst_pad_peer_query(run.harness()->sinkpad, q));
    gboolean live;
    GstClockTime min, max;
    gst_query_parse_latency(q, &live, &min, &max);
    fail_unless_equals_uint64(min, expected);
    fail_unless(!GST_CLOCK_TIME_IS_VALID(max) || max >= min);
    gst_query_unref(q);
    std::vector<GstBuffer*> out = run.finish();
    unref_all(out);
}
GST_END_TEST;

// moving-average lookahead=3: the first 3 frames are held, then one out per
// frame in; the latency query adds exactly 3 frames; EOS drains the rest.
GST_START_TEST(test_moving_average_holds_lookahead) {
    const int n = 16, lookahead = 3;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n, false);
    Stream run(info, {{"smoother", "moving-average"}, {"lookahead", "3"}});
    const GstClockTime upstream = 10 * GST_MSECOND;
    gst_harness_set_upstream_latency(run.harness(), upstream);

    std::vector<GstBuffer*> out;
    for (int i = 0; i < n; ++i) {
        run.push(seq.images[i], i);
        std::vector<GstBuffer*> got = run.pull_all();
        fail_unless_equals_int(got.size(), i < lookahead ? 0 : 1);
        out.insert(out.end(), got.begin(), got.end());
        if (i == 0) {
            // 3 frames at 30/1 on top of upstream's 10 ms: 110 ms, to the ns
            fail_unless_equals_uint64(gst_harness_query_latency(run.harness()),
                                      upstream + 100 * GST_MSECOND);
            fail_unless_equals_uint64(frames_latency(lookahead), 100 * GST_MSECOND);
        }
    }
    fail_unless_equals_uint64(gst_harness_query_latency(run.harness()),
                              upstream + 100 * GST_MSECOND);
    fail_unless_equals_int(out.size(), n - lookahead);

    std::vector<GstBuffer*> tail = run.finish();
    fail_unless_equals_int(tail.size(), lookahead);  // EOS pushes out every held frame
    out.insert(out.end(), tail.begin(), tail.end());
    fail_unless_equals_int(out.size(), n);
    for (size_t i = 0; i < out.size(); ++i)
        check_stamped(out[i], i, "moving-average lookahead=3", i);
    // The latency went 0 -> 3 frames when the smoother was built, once.
    fail_unless_equals_int(run.count(GST_MESSAGE_LATENCY), 1);
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
}
GST_END_TEST;

// kalman lookahead=5 is a fixed-lag smoother holding 5 frames; lookahead=0
// is causal; planner holds its look-ahead the same way. Set before the
// element starts: the latency is right before the first frame.
static const struct {
    const char* smoother;
    int lookahead;
} kLookaheads[] = {{"kalman", 5}, {"kalman", 0}, {"planner", 5}, {"planner", 0}};

GST_START_TEST(test_kalman_lookahead_latency) {
    const char* smoother = kLookaheads[__i__].smoother;
    const int lookahead = kLookaheads[__i__].lookahead;
    const int n = 10;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n, false);
    const std::string value = std::to_string(lookahead);
    Stream run(info,
               {{"smoother", smoother}, {"lookahead", value.c_str()}, {"crop-budget", "0.08"}},
               true);
    const GstClockTime upstream = 10 * GST_MSECOND;
    gst_harness_set_upstream_latency(run.harness(), upstream);

    fail_unless_equals_uint64(gst_harness_query_latency(run.harness()),
                              upstream + frames_latency(lookahead));
    std::vector<GstBuffer*> out;
    for (int i = 0; i < n; ++i) {
        run.push(seq.images[i], i);
        std::vector<GstBuffer*> got = run.pull_all();
        fail_unless_equals_int(got.size(), i < lookahead ? 0 : 1);
        out.insert(out.end(), got.begin(), got.end());
    }
    // Also through a plain LATENCY query on the element's src pad.
    GstQuery* q = gst_query_new_latency();
    fail_unless(gst_pad_peer_query(run.harness()->sinkpad, q));
    gboolean live;
    GstClockTime min, max;
    gst_query_parse_latency(q, &live, &min, &max);
    gst_query_unref(q);
    printf("test_kalman_lookahead_latency: smoother=%s lookahead=%d -> latency %" GST_TIME_FORMAT
           " (upstream %" GST_TIME_FORMAT ")\n",
           smoother, lookahead, GST_TIME_ARGS(min), GST_TIME_ARGS(upstream));
    fail_unless(live);
    fail_unless_equals_uint64(min, upstream + frames_latency(lookahead));
    if (lookahead == 5) fail_unless_equals_uint64(min - upstream, 166666667);  // 5/30 s, rounded up
    if (lookahead == 0) fail_unless_equals_uint64(min, upstream);
    fail_unless(!GST_CLOCK_TIME_IS_VALID(max) || max >= min);

    std::vector<GstBuffer*> tail = run.finish();
    fail_unless_equals_int(tail.size(), lookahead);
    out.insert(out.end(), tail.begin(), tail.end());
    fail_unless_equals_int(out.size(), n);
    for (size_t i = 0; i < out.size(); ++i) check_stamped(out[i], i, smoother, i);
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
}
GST_END_TEST;

/// Upstream events the harness source received so far that are RECONFIGURE.
static int take_reconfigures(GstHarness* h) {
    int n = 0;
    while (GstEvent* e = gst_harness_try_pull_upstream_event(h)) {
        n += GST_EVENT_TYPE(e) == GST_EVENT_RECONFIGURE;
        gst_event_unref(e);
    }
    return n;
}

// lookahead changed while streaming: at the next frame the held frames are
// finished (none lost), a latency message is posted, the query reports the
// new value, and the path restarts; more held frames ask upstream to
// renegotiate its allocation.
GST_START_TEST(test_lookahead_change_while_streaming) {
    const int n = 40, grow = 10, shrink = 25;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n, false);
    Stream run(info,
               {{"smoother", "moving-average"}, {"lookahead", "2"}, {"post-messages", "true"}});
    const GstClockTime upstream = 10 * GST_MSECOND;
    gst_harness_set_upstream_latency(run.harness(), upstream);

    std::vector<GstBuffer*> out;
    int latency_messages = 0;
    for (int i = 0; i < n; ++i) {
        int lookahead = -1;
        if (i == grow) lookahead = 6;
        if (i == shrink) lookahead = 1;
        if (lookahead >= 0) {
            latency_messages = run.count(GST_MESSAGE_LATENCY);
            take_reconfigures(run.harness());
            g_object_set(run.element(), "lookahead", guint(lookahead), nullptr);
        }
        run.push(seq.images[i], i);
        std::vector<GstBuffer*> got = run.pull_all();
        out.insert(out.end(), got.begin(), got.end());
        if (i == 0) {
            fail_unless_equals_int(run.count(GST_MESSAGE_LATENCY), 1);
            fail_unless_equals_uint64(gst_harness_query_latency(run.harness()),
                                      upstream + frames_latency(2));
        }
        if (lookahead < 0) continue;

        fail_unless_equals_int(run.count(GST_MESSAGE_LATENCY), latency_messages + 1);
        const GstClockTime latency = gst_harness_query_latency(run.harness());
        printf(
            "test_lookahead_change_while_streaming: lookahead=%d at frame %d -> latency "
            "%" GST_TIME_FORMAT "\n",
            lookahead, i, GST_TIME_ARGS(latency));
        fail_unless_equals_uint64(latency, upstream + frames_latency(lookahead));
        // every frame before the change is out: the rebuild finished them
        fail_unless_equals_int(out.size(), i);
        const int reconfigures = take_reconfigures(run.harness());
        if (i == grow)
            fail_unless(reconfigures >= 1,
                        "holding more frames did not ask upstream to reconfigure");
    }
    std::vector<GstBuffer*> tail = run.finish();
    fail_unless_equals_int(tail.size(), 1);
    out.insert(out.end(), tail.begin(), tail.end());

    fail_unless_equals_int(out.size(), n);  // count in == count out
    for (size_t i = 0; i < out.size(); ++i) check_stamped(out[i], i, "lookahead change", i);
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), n);
    for (int i : {grow, shrink}) {
        fail_unless(motions[i - 1].analysed);
        fail_unless(!motions[i].analysed, "lookahead change did not restart the path at frame %d",
                    i);
        fail_unless(motions[i + 1].analysed);
    }
    fail_unless_equals_int(run.count(GST_MESSAGE_LATENCY), latency_messages + 1);
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
}
GST_END_TEST;

// A flush drops the held frames: after it, only the new frames come out.
GST_START_TEST(test_flush_drops_held_frames) {
    const int lookahead = 3, before = 6, after = 10;
    const guint64 restart = 100;  // input index (and timestamps) after the flush
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, before + after, false);
    Stream run(info,
               {{"smoother", "moving-average"}, {"lookahead", "3"}, {"post-messages", "true"}});
    for (int i = 0; i < before; ++i) run.push(seq.images[i], i);
    std::vector<GstBuffer*> out = run.pull_all();
    fail_unless_equals_int(out.size(), before - lookahead);  // 3 still held
    for (size_t i = 0; i < out.size(); ++i) check_stamped(out[i], i, "before the flush", i);

    fail_unless(gst_harness_push_event(run.harness(), gst_event_new_flush_start()));
    fail_unless(gst_harness_push_event(run.harness(), gst_event_new_flush_stop(TRUE)));
    GstSegment segment;
    gst_segment_init(&segment, GST_FORMAT_TIME);
    fail_unless(gst_harness_push_event(run.harness(), gst_event_new_segment(&segment)));
    fail_unless(gst_harness_try_pull(run.harness()) == nullptr, "flushing pushed held frames out");

    std::vector<GstBuffer*> fresh;
    for (int k = 0; k < after; ++k) {
        run.push(seq.images[before + k], restart + k);
        std::vector<GstBuffer*> got = run.pull_all();
        // the held frames are gone, so the new ones fill the look-ahead again
        fail_unless_equals_int(got.size(), k < lookahead ? 0 : 1);
        fresh.insert(fresh.end(), got.begin(), got.end());
    }
    std::vector<GstBuffer*> tail = run.finish();
    fresh.insert(fresh.end(), tail.begin(), tail.end());
    fail_unless_equals_int(fresh.size(), after);
    for (size_t k = 0; k < fresh.size(); ++k) {
        fail_unless(GST_BUFFER_PTS(fresh[k]) >= frame_pts(restart),
                    "stale frame (PTS %" GST_TIME_FORMAT ") after the flush",
                    GST_TIME_ARGS(GST_BUFFER_PTS(fresh[k])));
        check_stamped(fresh[k], restart + k, "after the flush", k);
    }
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), before - lookahead + after);
    fail_unless_equals_uint64(motions[before - lookahead].timestamp, frame_pts(restart));
    fail_unless(!motions[before - lookahead].analysed,
                "first frame after the flush analysed against a flushed one");
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
    unref_all(fresh);
}
GST_END_TEST;

// DISCONT with held frames: they are finished with the path they had and
// come out at once, in order; nothing is dropped.
GST_START_TEST(test_discont_keeps_held_frames) {
    const int n = 20, cut = 10, lookahead = 3;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n, false);
    Stream run(info,
               {{"smoother", "moving-average"}, {"lookahead", "3"}, {"post-messages", "true"}});
    std::vector<GstBuffer*> out;
    for (int i = 0; i < n; ++i) {
        run.push(seq.images[i], i, i == cut);
        std::vector<GstBuffer*> got = run.pull_all();
        out.insert(out.end(), got.begin(), got.end());
        if (i == cut - 1) fail_unless_equals_int(out.size(), cut - lookahead);
        if (i == cut) fail_unless_equals_int(out.size(), cut);  // the 3 held frames came out
    }
    std::vector<GstBuffer*> tail = run.finish();
    fail_unless_equals_int(tail.size(), lookahead);
    out.insert(out.end(), tail.begin(), tail.end());

    fail_unless_equals_int(out.size(), n);
    for (size_t i = 0; i < out.size(); ++i) check_stamped(out[i], i, "DISCONT", i);
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), n);
    for (int i = 0; i < n; ++i) {
        fail_unless_equals_uint64(motions[i].timestamp, frame_pts(i));
        fail_unless(near(disstab::compose(motions[i].correction(), motions[i].path()),
                         motions[i].smoothed(), 1e-6),
                    "frame %d: correction o path != smoothed", i);
    }
    for (int i = cut - lookahead; i < cut; ++i)
        fail_unless(motions[i].analysed, "held frame %d lost its motion", i);
    fail_unless(!motions[cut].analysed, "DISCONT frame analysed against the previous one");
    fail_unless(near(motions[cut].path(), RigidTransform{}, 0.0), "path not restarted at DISCONT");
    fail_unless(motions[cut + 1].analysed);
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
}
GST_END_TEST;

// moving-average lookahead=5 (an 11-frame boxcar) on shaky footage: at least
// 3x less high-frequency translation jitter on the output pixels.
GST_START_TEST(test_moving_average_stabilizes) {
    const int n = 60, lookahead = 5;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, 640, 480);
    const Shaky seq = shaky({640, 480}, n, false, 4.0, 0.5);
    Stream run(info, {{"smoother", "moving-average"}, {"lookahead", "5"}});
    run.push_all(seq.images);
    std::vector<GstBuffer*> out = run.pull_all();
    fail_unless_equals_int(out.size(), n - lookahead);
    std::vector<GstBuffer*> tail = run.finish();
    out.insert(out.end(), tail.begin(), tail.end());
    fail_unless_equals_int(out.size(), n);
    for (size_t i = 0; i < out.size(); ++i)
        check_stamped(out[i], i, "moving-average lookahead=5", i);

    // The same footage and measurement as test_shaky_sequence_is_stabilized,
    // the EOS tail included (there the centred window shrinks, by design).
    // The 3-frame boxcar (lookahead=1) reaches only ~1.7x here.
    const JitterReport r = measure_stabilization(seq, out, info, 10);
    print_jitter("test_moving_average_stabilizes", r);
    fail_unless(r.translation_reduction() >= 3.0,
                "translation jitter reduced only %.2fx (input %.3f px, output %.3f px)",
                r.translation_reduction(), r.in.translation_px, r.out.translation_px);
    fail_unless(r.rotation_reduction() >= 2.0,
                "rotation jitter reduced only %.2fx (input %.3f deg, output %.3f deg)",
                r.rotation_reduction(), r.in.rotation_deg, r.out.rotation_deg);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 7. Properties.

static GParamSpec* find_property(GstElement* element, const char* name, GType type,
                                 GParamFlags flags) {
    GParamSpec* pspec = g_object_class_find_property(G_OBJECT_GET_CLASS(element), name);
    fail_unless(pspec != nullptr, "no property %s", name);
    fail_unless(
        G_PARAM_SPEC_VALUE_TYPE(pspec) == type || g_type_is_a(G_PARAM_SPEC_VALUE_TYPE(pspec), type),
        "property %s has type %s", name, g_type_name(G_PARAM_SPEC_VALUE_TYPE(pspec)));
    fail_unless((pspec->flags & flags) == flags, "property %s: flags 0x%x lack 0x%x", name,
                pspec->flags, flags);
    const char* blurb = g_param_spec_get_blurb(pspec);
    fail_unless(blurb != nullptr && strlen(blurb) > 30, "property %s has no real description",
                name);
    return pspec;
}

GST_START_TEST(test_properties) {
    GstElement* e = gst_element_factory_make("disstab", nullptr);
    fail_unless(e != nullptr);
    const disstab::StabilizerConfig defaults = disstab::recommended_config();
    const GParamFlags playing = GParamFlags(G_PARAM_READWRITE | GST_PARAM_MUTABLE_PLAYING);
    const GParamFlags tuning = GParamFlags(playing | GST_PARAM_CONTROLLABLE);

    GParamSpec* p = find_property(e, "method", G_TYPE_ENUM, playing);
    GEnumClass* method = G_ENUM_CLASS(g_type_class_ref(G_PARAM_SPEC_VALUE_TYPE(p)));
    fail_unless_equals_string(g_type_name(G_PARAM_SPEC_VALUE_TYPE(p)), "GstDisstabMethod");
    fail_unless_equals_int(method->n_values, 5);
    const std::pair<disstab::MethodKind, const char*> methods[] = {
        {disstab::MethodKind::KMeans, "kmeans"},
        {disstab::MethodKind::Block, "block"},
        {disstab::MethodKind::Phase, "phase"},
        {disstab::MethodKind::Harris, "harris"},
        {disstab::MethodKind::Anisotropy, "anisotropy"}};
    for (const auto& [kind, nick] : methods) {
        GEnumValue* v = g_enum_get_value(method, int(kind));
        fail_unless(v != nullptr, "no method value for %s", nick);
        fail_unless_equals_string(v->value_nick, nick);
    }
    fail_unless_equals_int(G_PARAM_SPEC_ENUM(p)->default_value, int(defaults.method));
    g_type_class_unref(method);

    p = find_property(e, "smoother", G_TYPE_ENUM, playing);
    GEnumClass* smoother = G_ENUM_CLASS(g_type_class_ref(G_PARAM_SPEC_VALUE_TYPE(p)));
    fail_unless_equals_string(g_type_name(G_PARAM_SPEC_VALUE_TYPE(p)), "GstDisstabSmoother");
    fail_unless_equals_string(
        g_enum_get_value(smoother, int(disstab::SmootherKind::Kalman))->value_nick, "kalman");
    fail_unless_equals_string(
        g_enum_get_value(smoother, int(disstab::SmootherKind::None))->value_nick, "none");
    GEnumValue* moving = g_enum_get_value(smoother, int(disstab::SmootherKind::MovingAverage));
    fail_unless(moving != nullptr, "no smoother value for SmootherKind::MovingAverage");
    fail_unless_equals_string(moving->value_nick, "moving-average");
    fail_unless(g_enum_get_value_by_nick(smoother, "moving-average") == moving);
    fail_unless_equals_int(G_PARAM_SPEC_ENUM(p)->default_value, int(defaults.smoother));
    g_type_class_unref(smoother);

    p = find_property(e, "lookahead", G_TYPE_UINT, playing);
    fail_unless_equals_int(G_PARAM_SPEC_UINT(p)->minimum, 0);
    fail_unless_equals_int(G_PARAM_SPEC_UINT(p)->maximum, 120);
    fail_unless_equals_int(G_PARAM_SPEC_UINT(p)->default_value, defaults.lookahead_frames);

    p = find_property(e, "analysis-scale", G_TYPE_DOUBLE, playing);
    fail_unless(G_PARAM_SPEC_DOUBLE(p)->minimum == 0.05 && G_PARAM_SPEC_DOUBLE(p)->maximum == 1.0);
    fail_unless(G_PARAM_SPEC_DOUBLE(p)->default_value == defaults.analysis_scale);

    p = find_property(e, "kalman-process-noise", G_TYPE_DOUBLE, tuning);
    fail_unless(G_PARAM_SPEC_DOUBLE(p)->minimum > 0.0 && G_PARAM_SPEC_DOUBLE(p)->maximum == 1e6);
    fail_unless(G_PARAM_SPEC_DOUBLE(p)->default_value == defaults.kalman.process_noise);
    p = find_property(e, "kalman-measurement-noise", G_TYPE_DOUBLE, tuning);
    fail_unless(G_PARAM_SPEC_DOUBLE(p)->minimum > 0.0 && G_PARAM_SPEC_DOUBLE(p)->maximum == 1e6);
    fail_unless(G_PARAM_SPEC_DOUBLE(p)->default_value == defaults.kalman.measurement_noise);

    p = find_property(e, "post-messages", G_TYPE_BOOLEAN, playing);
    fail_unless(!G_PARAM_SPEC_BOOLEAN(p)->default_value);

    p = find_property(e, "compensation", G_TYPE_ENUM, playing);
    fail_unless_equals_string(g_type_name(G_PARAM_SPEC_VALUE_TYPE(p)), "GstDisstabCompensation");
    GEnumClass* comp = G_ENUM_CLASS(g_type_class_ref(G_PARAM_SPEC_VALUE_TYPE(p)));
    fail_unless_equals_string(
        g_enum_get_value(comp, int(disstab::CompensationKind::FrameToFrame))->value_nick,
        "frame-to-frame");
    fail_unless_equals_string(
        g_enum_get_value(comp, int(disstab::CompensationKind::Reference))->value_nick, "reference");
    fail_unless_equals_int(G_PARAM_SPEC_ENUM(p)->default_value, int(defaults.compensation));
    g_type_class_unref(comp);
    for (const char* name : {"max-shift-x", "max-shift-y", "max-angle"}) {
        p = find_property(e, name, G_TYPE_DOUBLE, tuning);
        fail_unless(G_PARAM_SPEC_DOUBLE(p)->minimum == -1.0 &&
                        G_PARAM_SPEC_DOUBLE(p)->default_value == -1.0,
                    "%s: -1 (unlimited) is the minimum and the default", name);
    }

    // Round trip through the instance.
    g_object_set(e, "analysis-scale", 0.25, "kalman-process-noise", 0.5, "smoother", 1,
                 "post-messages", TRUE, nullptr);
    gdouble scale, noise;
    gint sm;
    gboolean post;
    g_object_get(e, "analysis-scale", &scale, "kalman-process-noise", &noise, "smoother", &sm,
                 "post-messages", &post, nullptr);
    fail_unless(scale == 0.25 && noise == 0.5 && sm == 1 && post);
    gst_util_set_object_arg(G_OBJECT(e), "smoother", "moving-average");
    g_object_set(e, "lookahead", 120u, nullptr);
    guint lookahead = 0;
    g_object_get(e, "smoother", &sm, "lookahead", &lookahead, nullptr);
    fail_unless(sm == int(disstab::SmootherKind::MovingAverage) && lookahead == 120);
    gst_object_unref(e);
}
GST_END_TEST;

/// The default of a property as docs/element.md writes it ("" when the
/// default is not a fixed value: names, objects). Like gst-inspect-1.0, the
/// value of a new instance, not the pspec's: GstVideoFilter turns `qos` on.
static std::string default_text(GstElement* e, GParamSpec* p) {
    GValue value = G_VALUE_INIT;
    g_value_init(&value, G_PARAM_SPEC_VALUE_TYPE(p));
    g_object_get_property(G_OBJECT(e), g_param_spec_get_name(p), &value);
    struct Unset {
        GValue* v;
        ~Unset() { g_value_unset(v); }
    } unset{&value};
    const GValue* v = &value;
    char buf[64];
    if (G_VALUE_HOLDS_BOOLEAN(v)) return g_value_get_boolean(v) ? "true" : "false";
    if (G_VALUE_HOLDS_UINT(v)) return std::to_string(g_value_get_uint(v));
    if (G_VALUE_HOLDS_INT(v)) return std::to_string(g_value_get_int(v));
    if (G_VALUE_HOLDS_DOUBLE(v)) {
        g_snprintf(buf, sizeof buf, "%g", g_value_get_double(v));
        return buf;
    }
    if (G_VALUE_HOLDS_ENUM(v)) {
        GEnumClass* klass = G_ENUM_CLASS(g_type_class_ref(G_VALUE_TYPE(v)));
        GEnumValue* e = g_enum_get_value(klass, g_value_get_enum(v));
        std::string nick = e ? e->value_nick : "?";
        g_type_class_unref(klass);
        return nick;
    }
    return "";
}

static std::string trim(const std::string& s) {
    const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// docs/element.md documents every property the element has (the inherited
// ones too, as gst-inspect-1.0 lists them), none it lacks, with the right
// PLAYING flag and default.
GST_START_TEST(test_properties_documented) {
    std::ifstream file(DISSTAB_ELEMENT_DOC);
    fail_unless(file.good(), "cannot read %s", DISSTAB_ELEMENT_DOC);
    std::stringstream text;
    text << file.rdbuf();
    const std::string doc = text.str();
    const size_t begin = doc.find("\n## Properties\n");
    fail_unless(begin != std::string::npos, "no Properties section in %s", DISSTAB_ELEMENT_DOC);
    const size_t end = doc.find("\n## ", begin + 1);
    std::istringstream section(
        doc.substr(begin, end == std::string::npos ? std::string::npos : end - begin));

    // | `name` | type | range, default `x` | yes/no | what it does |
    std::map<std::string, std::vector<std::string>> rows;
    for (std::string line; std::getline(section, line);) {
        if (line.rfind("| `", 0) != 0) continue;
        std::vector<std::string> cells;
        std::stringstream cols(line.substr(1));
        for (std::string c; std::getline(cols, c, '|');) cells.push_back(trim(c));
        fail_unless(cells.size() >= 5, "malformed property row: %s", line.c_str());
        const std::string name = cells[0].substr(1, cells[0].size() - 2);  // strip the backticks
        fail_unless(rows.emplace(name, cells).second, "property %s documented twice", name.c_str());
    }

    GstElement* e = gst_element_factory_make("disstab", nullptr);
    fail_unless(e != nullptr);
    guint n = 0;
    GParamSpec** specs = g_object_class_list_properties(G_OBJECT_GET_CLASS(e), &n);
    for (guint i = 0; i < n; ++i) {
        const char* name = g_param_spec_get_name(specs[i]);
        const auto row = rows.find(name);
        fail_unless(row != rows.end(), "property %s is not in the table of %s", name,
                    DISSTAB_ELEMENT_DOC);
        const std::vector<std::string>& cells = row->second;
        const bool playing = (specs[i]->flags & GST_PARAM_MUTABLE_PLAYING) != 0;
        fail_unless((cells[3].rfind("yes", 0) == 0) == playing,
                    "property %s: PLAYING column '%s', flag %s", name, cells[3].c_str(),
                    playing ? "set" : "not set");
        const std::string def = default_text(e, specs[i]);
        if (!def.empty())
            fail_unless(cells[2].find("default `" + def + "`") != std::string::npos,
                        "property %s: default `%s` not in '%s'", name, def.c_str(),
                        cells[2].c_str());
        if (G_IS_PARAM_SPEC_ENUM(specs[i])) {
            GEnumClass* klass = G_PARAM_SPEC_ENUM(specs[i])->enum_class;
            for (guint v = 0; v < klass->n_values; ++v)
                fail_unless(cells[2].find(std::string("`") + klass->values[v].value_nick + "`") !=
                                std::string::npos,
                            "property %s: value %s not documented", name,
                            klass->values[v].value_nick);
        }
        rows.erase(row);
    }
    g_free(specs);
    gst_object_unref(e);
    for (const auto& r : rows)
        fail("%s documents a property %s the element does not have", DISSTAB_ELEMENT_DOC,
             r.first.c_str());
}
GST_END_TEST;

// What gst-inspect-1.0 shows (issue 15): a one-sentence blurb per property
// (the details are in docs/element.md), minimums a user can read, and the
// author and origin the build was configured with.
GST_START_TEST(test_inspect_text) {
    GstElement* e = gst_element_factory_make("disstab", nullptr);
    fail_unless(e != nullptr);
    guint n = 0;
    GParamSpec** specs = g_object_class_list_properties(G_OBJECT_GET_CLASS(e), &n);
    for (guint i = 0; i < n; ++i) {
        if (specs[i]->owner_type != G_OBJECT_TYPE(e))
            continue;  // GstObject's and GstBaseTransform's
        const char* name = g_param_spec_get_name(specs[i]);
        const std::string blurb = g_param_spec_get_blurb(specs[i]);
        fail_unless(!blurb.empty() && blurb.size() <= 150, "%s: blurb of %zu characters", name,
                    blurb.size());
        fail_unless(blurb.find(". ") == std::string::npos && blurb.back() != '.',
                    "%s: blurb of more than one sentence: %s", name, blurb.c_str());
        if (G_IS_PARAM_SPEC_DOUBLE(specs[i])) {
            const double min = G_PARAM_SPEC_DOUBLE(specs[i])->minimum;
            fail_unless(min <= 0.0 || min >= 1e-9, "%s: minimum %g", name, min);
        }
    }
    g_free(specs);

    GstElementFactory* factory = gst_element_get_factory(e);
    const char* author = gst_element_factory_get_metadata(factory, GST_ELEMENT_METADATA_AUTHOR);
    fail_unless_equals_string(author, "The disstab developers");
    GstPlugin* plugin = gst_plugin_load_by_name("disstab");
    fail_unless(plugin != nullptr);
    fail_unless_equals_string(gst_plugin_get_origin(plugin), DISSTAB_PACKAGE_ORIGIN);
    fail_unless_equals_string(gst_plugin_get_package(plugin), DISSTAB_PACKAGE_NAME);
    gst_object_unref(plugin);
    gst_object_unref(e);
}
GST_END_TEST;

static double mean_abs_correction(const std::vector<Motion>& m, int from, int to) {
    double sum = 0;
    for (int i = from; i < to; ++i) sum += m[i].correction_shift();
    return sum / (to - from);
}

GST_START_TEST(test_retune_while_streaming) {
    const int n = 40, change = 20;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n, false);
    Stream base(info, {{"smoother", "kalman"},
                       {"border", "black"},
                       {"crop-budget", "0"},
                       {"post-messages", "true"}});
    Stream tuned(info, {{"smoother", "kalman"},
                        {"border", "black"},
                        {"crop-budget", "0"},
                        {"post-messages", "true"}});
    base.push_all(seq.images);
    for (int i = 0; i < n; ++i) {
        if (i == change) g_object_set(tuned.element(), "kalman-process-noise", 100.0, nullptr);
        tuned.push(seq.images[i], i);
    }
    std::vector<GstBuffer*> out_base = base.finish(), out_tuned = tuned.finish();
    fail_unless_equals_int(out_tuned.size(), n);
    const auto mb = base.motions(), mt = tuned.motions();
    fail_unless_equals_int(mt.size(), n);

    for (int i = 0; i < change; ++i)
        fail_unless(near(mb[i].correction(), mt[i].correction(), 1e-9), "run differs at %d", i);
    for (int i = 1; i < n; ++i)
        fail_unless(mt[i].analysed, "retuning reset the path at frame %d", i);
    // Path continues across the change (no reset)...
    const RigidTransform motion{mt[change].dx, mt[change].dy,
                                disstab::rad_from_deg(mt[change].dtheta)};
    fail_unless(near(mt[change].path(), disstab::compose(motion, mt[change - 1].path()), 1e-6));
    // ...and the new noise took effect: the filter follows the shake closely.
    const double cb = mean_abs_correction(mb, change + 5, n),
                 ct = mean_abs_correction(mt, change + 5, n);
    printf(
        "test_retune_while_streaming: mean |correction| %.3f px (default) vs %.3f px (process "
        "noise 100)\n",
        cb, ct);
    fail_unless(ct < 0.5 * cb, "retune had no effect: mean |correction| %.3f vs %.3f px", ct, cb);
    unref_all(out_base);
    unref_all(out_tuned);
}
GST_END_TEST;

GST_START_TEST(test_rebuild_while_streaming) {
    const int n = 16, change = 8;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n, false);
    Stream run(info, {{"post-messages", "true"}});
    for (int i = 0; i < n; ++i) {
        if (i == change) g_object_set(run.element(), "analysis-scale", 0.25, nullptr);
        run.push(seq.images[i], i);
    }
    std::vector<GstBuffer*> out = run.finish();
    fail_unless_equals_int(out.size(), n);
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), n);
    fail_unless(motions[change - 1].analysed);
    fail_unless(!motions[change].analysed,
                "analysis-scale change did not restart at the next frame");
    fail_unless(motions[change + 1].analysed, "not analysing at the new scale");
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
}
GST_END_TEST;

GST_START_TEST(test_stress_properties) {
    const int n = 30;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_NV12, 320, 240);
    const Shaky seq = shaky({320, 240}, n, true);
    Stream run(info, {{"post-messages", "true"}});
    GValue a = G_VALUE_INIT, b = G_VALUE_INIT;
    g_value_init(&a, G_TYPE_DOUBLE);
    g_value_init(&b, G_TYPE_DOUBLE);
    g_value_set_double(&a, 0.01);
    g_value_set_double(&b, 10.0);
    GstHarnessThread* ta =
        gst_harness_stress_property_start_full(run.harness(), "kalman-process-noise", &a, 100);
    GstHarnessThread* tb =
        gst_harness_stress_property_start_full(run.harness(), "kalman-process-noise", &b, 100);
    GstHarnessThread* tc =
        gst_harness_stress_property_start_full(run.harness(), "kalman-measurement-noise", &b, 100);
    run.push_all(seq.images);
    fail_unless(gst_harness_stress_thread_stop(ta) > 0);
    fail_unless(gst_harness_stress_thread_stop(tb) > 0);
    fail_unless(gst_harness_stress_thread_stop(tc) > 0);
    std::vector<GstBuffer*> out = run.finish();
    fail_unless_equals_int(out.size(), n);
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), n);
    for (int i = 1; i < n; ++i)
        fail_unless(motions[i].analysed, "tuning reset the path at frame %d", i);
    fail_unless_equals_int(run.count(GST_MESSAGE_ERROR), 0);
    unref_all(out);
}
GST_END_TEST;

GST_START_TEST(test_smoother_none_reports_only) {
    const int n = 10;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, 320, 240);
    const Shaky seq = shaky({320, 240}, n, true);
    Stream run(info, {{"border", "black"},
                      {"crop-budget", "0"},
                      {"smoother", "none"},
                      {"post-messages", "true"}});
    run.push_all(seq.images);
    std::vector<GstBuffer*> out = run.finish();
    fail_unless_equals_int(out.size(), n);
    for (int i = 0; i < n; ++i) {
        GstBuffer* in = make_frame(info, seq.images[i]);
        fail_unless(frames_identical(in, out[i], info), "smoother=none changed frame %d", i);
        gst_buffer_unref(in);
    }
    const auto motions = run.motions();
    fail_unless_equals_int(motions.size(), n);
    double moved = 0;
    for (int i = 1; i < n; ++i) {
        fail_unless(motions[i].analysed, "frame %d not analysed", i);
        // Exactly the identity, so that the element copies instead of warping.
        fail_unless(motions[i].correction().is_identity(),
                    "frame %d: correction (%g, %g, %g) is not exactly identity", i,
                    motions[i].correction().dx_px, motions[i].correction().dy_px,
                    motions[i].correction().angle_rad);
        moved += std::hypot(motions[i].dx, motions[i].dy);
    }
    fail_unless(moved > 1.0 * (n - 1), "no motion reported (mean %.3f px)", moved / (n - 1));
    unref_all(out);
}
GST_END_TEST;

// ---------------------------------------------------------------------------

static Suite* disstab_suite(void) {
    Suite* s = suite_create("disstab");
    TCase* formats = tcase_create("formats");
    TCase* stabilize = tcase_create("stabilize");
    TCase* stream = tcase_create("stream");
    TCase* lookahead = tcase_create("lookahead");
    TCase* props = tcase_create("properties");

    suite_add_tcase(s, formats);
    tcase_add_loop_test(formats, test_formats_negotiate, 0, G_N_ELEMENTS(kFormats));
    tcase_add_loop_test(formats, test_identical_frames_unchanged, 0, G_N_ELEMENTS(kFormats));
    tcase_add_loop_test(formats, test_every_plane_warped, 0, G_N_ELEMENTS(kFormats));

    suite_add_tcase(s, stabilize);
    tcase_add_test(stabilize, test_shaky_sequence_is_stabilized);
    tcase_add_loop_test(stabilize, test_motion_messages, 0, G_N_ELEMENTS(kKMeansFlows));
    tcase_add_test(stabilize, test_smoother_none_reports_only);
    tcase_add_test(stabilize, test_correction_limits);
    tcase_add_test(stabilize, test_reference_compensation);

    suite_add_tcase(s, stream);
    tcase_add_test(stream, test_too_small_passes_through);
    tcase_add_test(stream, test_black_frames);
    tcase_add_test(stream, test_discont_resets);
    tcase_add_test(stream, test_flush_resets);
    tcase_add_test(stream, test_caps_change_resets);
    tcase_add_test(stream, test_latency_query);

    suite_add_tcase(s, lookahead);
    tcase_add_test(lookahead, test_moving_average_holds_lookahead);
    tcase_add_loop_test(lookahead, test_kalman_lookahead_latency, 0, G_N_ELEMENTS(kLookaheads));
    tcase_add_test(lookahead, test_lookahead_change_while_streaming);
    tcase_add_test(lookahead, test_flush_drops_held_frames);
    tcase_add_test(lookahead, test_discont_keeps_held_frames);
    tcase_add_test(lookahead, test_moving_average_stabilizes);

    suite_add_tcase(s, props);
    tcase_add_test(props, test_properties);
    tcase_add_test(props, test_properties_documented);
    tcase_add_test(props, test_inspect_text);
    tcase_add_test(props, test_retune_while_streaming);
    tcase_add_test(props, test_rebuild_while_streaming);
    tcase_add_test(props, test_stress_properties);
    return s;
}

GST_CHECK_MAIN(disstab);
