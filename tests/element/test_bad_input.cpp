// Input a live camera or a broken upstream can send: odd and extreme sizes,
// padded strides, frames too small to analyse, content without usable
// structure (black, white, noise, flat, a smooth ramp), a flash, a hard
// scene cut, motion beyond every estimator's reach, repeated frames. The
// element must output every frame, never an error, never a NaN (every
// gdouble of every message and the affine meta of every buffer are checked),
// and never swing the picture on a frame it cannot measure.

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "element_harness.hpp"

using namespace element_test;

/// Every output buffer carries a finite affine transformation meta.
static void check_meta_finite(const std::vector<GstBuffer*>& out) {
    for (size_t k = 0; k < out.size(); ++k) {
        GstVideoAffineTransformationMeta* meta =
            reinterpret_cast<GstVideoAffineTransformationMeta*>(
                gst_buffer_get_meta(out[k], GST_VIDEO_AFFINE_TRANSFORMATION_META_API_TYPE));
        fail_unless(meta != nullptr, "buffer %zu without an affine meta", k);
        for (int i = 0; i < 16; ++i)
            fail_unless(std::isfinite(meta->matrix[i]), "buffer %zu: meta matrix[%d] is %f", k, i,
                        meta->matrix[i]);
    }
}

/// Pushes `images` as frames 0.., finishes, checks the buffer count, the
/// timestamps, the metas and the absence of errors; returns the outputs.
static std::vector<GstBuffer*> run_all(Stream& s, const std::vector<cv::Mat>& images) {
    s.push_all(images);
    std::vector<GstBuffer*> out = s.finish();
    fail_unless_equals_int(out.size(), images.size());
    for (size_t k = 0; k < out.size(); ++k)
        fail_unless_equals_uint64(GST_BUFFER_PTS(out[k]), frame_pts(k));
    check_meta_finite(out);
    fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
    return out;
}

static double max_correction(const std::vector<Motion>& m, size_t from = 0, size_t to = SIZE_MAX) {
    double worst = 0;
    for (size_t k = from; k < std::min(to, m.size()); ++k)
        worst = std::max(worst, m[k].correction_shift());
    return worst;
}

// ---------------------------------------------------------------------------
// 1. Sizes. Too small to analyse at the default analysis-scale (0.5: under
// 32 px on a side at analysis): passed through unchanged, one warning, no
// error. Odd sizes that are analysed: every plane of I420 (odd chroma
// sizes) warped, nothing out of bounds.

struct SizeCase {
    int width, height;
    GstVideoFormat format;
};
static const SizeCase kSmall[] = {
    {33, 17, GST_VIDEO_FORMAT_I420},  {1, 1, GST_VIDEO_FORMAT_I420},
    {8191, 2, GST_VIDEO_FORMAT_I420}, {1, 1, GST_VIDEO_FORMAT_GRAY8},
    {33, 17, GST_VIDEO_FORMAT_BGRx},  {2, 8191, GST_VIDEO_FORMAT_NV12},
};

GST_START_TEST(test_too_small_passes_through) {
    const SizeCase& c = kSmall[__i__];
    const GstVideoInfo info = video_info(c.format, c.width, c.height);
    Stream s(info, {{"border", "black"}, {"crop-budget", "0"}, {"post-messages", "true"}});
    const Shaky seq = shaky({c.width, c.height}, 6, true, 1.0, 0.2);
    std::vector<GstBuffer*> out = run_all(s, seq.images);
    for (size_t k = 0; k < out.size(); ++k) {
        GstBuffer* in = make_frame(info, seq.images[k]);
        fail_unless(frames_identical(in, out[k], info), "%dx%d %s: frame %zu changed", c.width,
                    c.height, gst_video_format_to_string(c.format), k);
        gst_buffer_unref(in);
    }
    const auto m = s.motions();
    fail_unless_equals_int(m.size(), out.size());
    for (const Motion& x : m) fail_unless(!x.analysed && x.correction().is_identity());
    fail_unless_equals_int(s.count(GST_MESSAGE_WARNING), 1);
    unref_all(out);
}
GST_END_TEST;

static const SizeCase kOdd[] = {
    {161, 97, GST_VIDEO_FORMAT_I420},
    {161, 97, GST_VIDEO_FORMAT_NV12},
    {67, 65, GST_VIDEO_FORMAT_RGBA},
};

GST_START_TEST(test_odd_sizes_analysed) {
    const SizeCase& c = kOdd[__i__];
    const int n = 12;
    const GstVideoInfo info = video_info(c.format, c.width, c.height);
    Stream s(info, {{"post-messages", "true"}, {"analysis-scale", c.width < 100 ? "1.0" : "0.5"}});
    const Shaky seq = shaky({c.width, c.height}, n, true, 2.0, 0.3);
    std::vector<GstBuffer*> out = run_all(s, seq.images);
    const auto m = s.motions();
    fail_unless_equals_int(m.size(), n);
    int analysed = 0, warped = 0;
    for (int k = 1; k < n; ++k) analysed += m[k].analysed;
    fail_unless(analysed >= n - 2, "%dx%d: only %d of %d frames analysed", c.width, c.height,
                analysed, n - 1);
    fail_unless_equals_int(s.count(GST_MESSAGE_WARNING), 0);
    // A corrected frame differs from its input in every plane (chroma of
    // odd size included): the warp reached all of them.
    for (int k = 1; k < n; ++k) {
        if (m[k].correction_shift() < 1.0) continue;
        ++warped;
        GstBuffer* in = make_frame(info, seq.images[k]);
        const auto pin = planes_of(in, info), pout = planes_of(out[k], info);
        for (size_t p = 0; p < pin.size(); ++p)
            fail_unless(count_different(pin[p], pout[p]) > 0,
                        "frame %d corrected by %.1f px, plane %zu unchanged", k,
                        m[k].correction_shift(), p);
        gst_buffer_unref(in);
    }
    fail_unless(warped > 0, "no frame corrected");
    unref_all(out);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 2. Padded strides and plane offsets (a GstVideoMeta, as decoders and
// cameras allocate): the result is exactly that of tightly packed frames,
// and the padding (filled with 0xEE) never leaks into the picture.

static GstBuffer* make_padded_frame(const GstVideoInfo& info, const cv::Mat& image, guint64 index) {
    GstVideoInfo padded = info;
    GstVideoAlignment align;
    gst_video_alignment_reset(&align);
    align.padding_top = 3;
    align.padding_left = 0;
    align.padding_right = 40;
    align.padding_bottom = 5;
    for (int i = 0; i < GST_VIDEO_MAX_PLANES; ++i)
        align.stride_align[i] = 63;  // strides multiple of 64
    fail_unless(gst_video_info_align(&padded, &align));
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&padded) + 64, nullptr);
    gst_buffer_memset(buf, 0, 0xEE, gst_buffer_get_size(buf));
    gsize offsets[GST_VIDEO_MAX_PLANES];
    gint strides[GST_VIDEO_MAX_PLANES];
    for (guint p = 0; p < GST_VIDEO_INFO_N_PLANES(&padded); ++p) {
        // the first visible pixel after the top padding rows: a real offset
        offsets[p] = GST_VIDEO_INFO_PLANE_OFFSET(&padded, p) + 16;
        strides[p] = GST_VIDEO_INFO_PLANE_STRIDE(&padded, p);
        fail_unless(strides[p] > GST_VIDEO_INFO_PLANE_STRIDE(&info, p), "stride not padded");
    }
    gst_buffer_add_video_meta_full(buf, GST_VIDEO_FRAME_FLAG_NONE, GST_VIDEO_INFO_FORMAT(&info),
                                   GST_VIDEO_INFO_WIDTH(&info), GST_VIDEO_INFO_HEIGHT(&info),
                                   GST_VIDEO_INFO_N_PLANES(&info), offsets, strides);
    // make_frame's filling, through the meta's layout
    GstBuffer* tight = make_frame(info, image);
    GstVideoFrame src, dst;
    fail_unless(gst_video_frame_map(&src, &info, tight, GST_MAP_READ));
    fail_unless(gst_video_frame_map(&dst, &info, buf, GST_MAP_WRITE));
    fail_unless(GST_VIDEO_FRAME_PLANE_STRIDE(&dst, 0) == strides[0],
                "the meta's stride was not used");
    fail_unless(gst_video_frame_copy(&dst, &src));
    gst_video_frame_unmap(&dst);
    gst_video_frame_unmap(&src);
    gst_buffer_unref(tight);
    stamp(buf, index);
    return buf;
}

static const GstVideoFormat kFormats[] = {GST_VIDEO_FORMAT_I420, GST_VIDEO_FORMAT_NV12,
                                          GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_BGRx};

GST_START_TEST(test_padded_strides) {
    const GstVideoFormat format = kFormats[__i__];
    const int n = 10, w = 202, h = 150;
    const GstVideoInfo info = video_info(format, w, h);
    const Shaky seq = shaky({w, h}, n, true, 3.0, 0.4);

    Stream tight(info, {{"post-messages", "true"}});
    std::vector<GstBuffer*> expected = run_all(tight, seq.images);

    Stream padded(info, {{"post-messages", "true"}});
    for (int i = 0; i < n; ++i)
        fail_unless_equals_int(padded.push_buffer(make_padded_frame(info, seq.images[i], i)),
                               GST_FLOW_OK);
    std::vector<GstBuffer*> out = padded.finish();
    fail_unless_equals_int(out.size(), n);
    check_meta_finite(out);
    fail_unless_equals_int(padded.count(GST_MESSAGE_ERROR), 0);

    const auto mt = tight.motions(), mp = padded.motions();
    fail_unless_equals_int(mp.size(), n);
    double shift = 0;
    for (int k = 0; k < n; ++k) {
        fail_unless(mp[k].analysed == mt[k].analysed);
        fail_unless(std::abs(mp[k].dx - mt[k].dx) < 1e-6 && std::abs(mp[k].dy - mt[k].dy) < 1e-6,
                    "frame %d: motion (%.3f, %.3f) with padding, (%.3f, %.3f) without", k, mp[k].dx,
                    mp[k].dy, mt[k].dx, mt[k].dy);
        fail_unless(frames_identical(out[k], expected[k], info),
                    "%s frame %d: padded input gave other pixels",
                    gst_video_format_to_string(format), k);
        shift = std::max(shift, mp[k].correction_shift());
    }
    fail_unless(shift > 1.0, "nothing was warped: the comparison proves nothing");
    unref_all(out);
    unref_all(expected);
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 3. Content without usable structure. Uniform frames (black, white, mid
// grey) and a smooth ramp carry no motion: confidence 0 or low, and the
// picture is not moved. Independent noise frames have no motion to find: no
// estimate may come with a high confidence, and the correction stays small.

static cv::Mat uniform(int v) {
    return cv::Mat(240, 320, CV_8UC1, cv::Scalar(v));
}

static cv::Mat ramp() {
    cv::Mat m(240, 320, CV_8UC1);
    for (int y = 0; y < m.rows; ++y)
        for (int x = 0; x < m.cols; ++x)
            m.at<uchar>(y, x) = cv::saturate_cast<uchar>(40 + x * 0.5 + y * 0.2);
    return m;
}

GST_START_TEST(test_featureless_frames) {
    const char* method = method_nicks()[__i__];
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, 320, 240);
    const std::vector<std::pair<const char*, cv::Mat>> kinds = {
        {"black", uniform(0)}, {"white", uniform(255)}, {"grey", uniform(128)}, {"ramp", ramp()}};
    for (const auto& kind : kinds) {
        Stream s(info, {{"border", "black"},
                        {"crop-budget", "0"},
                        {"post-messages", "true"},
                        {"method", method}});
        std::vector<GstBuffer*> out = run_all(s, std::vector<cv::Mat>(8, kind.second));
        GstBuffer* in = make_frame(info, kind.second);
        for (size_t k = 0; k < out.size(); ++k)
            fail_unless(frames_identical(in, out[k], info), "%s, %s: frame %zu changed", method,
                        kind.first, k);
        gst_buffer_unref(in);
        for (const Motion& m : s.motions()) {
            fail_unless(m.correction_shift() < 0.01, "%s, %s: corrected by %.3f px", method,
                        kind.first, m.correction_shift());
            if (kind.first != std::string("ramp"))
                fail_unless(m.confidence == 0.0, "%s, %s: confidence %.2f", method, kind.first,
                            m.confidence);
        }
        unref_all(out);
    }
}
GST_END_TEST;

static std::vector<Motion> run_noise(const char* method, int n) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    std::vector<cv::Mat> images;
    cv::RNG rng(1234);
    for (int i = 0; i < n; ++i) {
        cv::Mat m(240, 320, CV_8UC1);
        rng.fill(m, cv::RNG::UNIFORM, 0, 256);
        images.push_back(m);
    }
    Stream s(info, {{"post-messages", "true"}, {"method", method}});
    std::vector<GstBuffer*> out = run_all(s, images);
    unref_all(out);
    return s.motions();
}

GST_START_TEST(test_noise_frames) {
    const char* method = method_nicks()[__i__];
    const int n = 10;
    const auto m = run_noise(method, n);
    for (int k = 1; k < n; ++k)
        fail_unless(m[k].confidence < 0.5,
                    "%s: frame %d of pure noise: motion (%.1f, %.1f) with confidence %.2f", method,
                    k, m[k].dx, m[k].dy, m[k].confidence);
    // Nothing should be trusted, so nothing followed: the picture stays put.
    // (kmeans failed this until its confidence compared the aligned frames:
    // 0.17-0.28 on noise, and the picture wandered by ~3 px.)
    fail_unless(max_correction(m) < 2.0, "%s: noise moved the picture by %.1f px", method,
                max_correction(m));
}
GST_END_TEST;

// ---------------------------------------------------------------------------
// 4. Events in otherwise good footage, compared with the same footage
// without the event.

struct Reference {
    std::vector<Motion> m;
};

static Reference reference_run(const GstVideoInfo& info, const std::vector<cv::Mat>& images,
                               std::initializer_list<std::pair<const char*, const char*>> props) {
    Stream s(info, props);
    std::vector<GstBuffer*> out = run_all(s, images);
    unref_all(out);
    return {s.motions()};
}

/// One frame much brighter (a flash, an auto-exposure glitch): the camera
/// path around it stays within 2 px of the path without the flash, and so
/// does the correction.
GST_START_TEST(test_flash_frame) {
    const char* method = method_nicks()[__i__];
    const int n = 20, flash = 10;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, n, false, 3.0, 0.3);
    std::vector<cv::Mat> images = seq.images;
    images[flash] = images[flash] * 1.6 + 90;  // saturating: much of the frame clips to white
    const Reference ref =
        reference_run(info, seq.images, {{"post-messages", "true"}, {"method", method}});
    Stream s(info, {{"post-messages", "true"}, {"method", method}});
    std::vector<GstBuffer*> out = run_all(s, images);
    const auto m = s.motions();
    for (int k = flash; k < n; ++k) {
        const double dc = std::hypot(m[k].correction_x - ref.m[k].correction_x,
                                     m[k].correction_y - ref.m[k].correction_y);
        fail_unless(dc < 2.0, "%s: frame %d, %d after the flash: correction off by %.1f px", method,
                    k, k - flash, dc);
    }
    unref_all(out);
}
GST_END_TEST;

/// A hard cut to another scene. Across the cut the estimate must not be
/// trusted (no swing of the picture: the correction changes by no more than
/// the shake), and within two frames the element measures the new scene
/// again (frame to frame), or has re-anchored on it (reference).
GST_START_TEST(test_scene_cut) {
    const bool reference = __i__ == 1;
    const int n = 24, cut = 10;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky a = shaky({320, 240}, n, false, 2.0, 0.2, 11);
    const Shaky b = shaky({320, 240}, n, false, 2.0, 0.2, 99);
    std::vector<cv::Mat> images(a.images.begin(), a.images.begin() + cut);
    images.insert(images.end(), b.images.begin() + cut, b.images.end());
    Stream s(info, {{"post-messages", "true"},
                    {"compensation", reference ? "reference" : "frame-to-frame"}});
    std::vector<GstBuffer*> out = run_all(s, images);
    const auto m = s.motions();
    const double jump = std::hypot(m[cut].correction_x - m[cut - 1].correction_x,
                                   m[cut].correction_y - m[cut - 1].correction_y);
    fail_unless(jump < 8.0, "the cut swung the picture by %.1f px (dx %.1f, confidence %.2f)", jump,
                m[cut].dx, m[cut].confidence);
    if (reference) {
        bool reanchored = false;
        for (int k = cut; k <= cut + 2; ++k) reanchored = reanchored || m[k].reanchored;
        fail_unless(reanchored, "no new reference within 2 frames of the cut");
    } else {
        for (int k = cut + 2; k < n; ++k)
            fail_unless(m[k].analysed && m[k].confidence > 0.5,
                        "frame %d, %d after the cut: confidence %.2f", k, k - cut, m[k].confidence);
    }
    fail_unless(max_correction(m) < 20.0, "correction of %.1f px", max_correction(m));
    unref_all(out);
}
GST_END_TEST;

/// One jump of 70 px (a third of the frame), beyond the search range of
/// block matching and most flows at analysis scale 0.5. Whatever a method
/// makes of it, a wrong estimate never comes with high confidence, the
/// picture does not swing at the jump, the limits (max-shift-x/y) hold,
/// and the frame after the jump is measured normally again.
GST_START_TEST(test_huge_motion) {
    const char* method = method_nicks()[__i__];
    const int n = 14, jump_at = 7;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    disstab::synth::SyntheticScene scene({320, 240}, 11, false, 0.8);
    std::vector<disstab::RigidTransform> poses;
    std::vector<cv::Mat> images;
    for (int i = 0; i < n; ++i) {
        poses.push_back({(i >= jump_at ? 70.0 : 0.0) + (i % 2 ? 1.5 : -1.5), (i % 3) - 1.0, 0.0});
        images.push_back(scene.render(poses.back(), i));
    }
    Stream s(info, {{"post-messages", "true"},
                    {"method", method},
                    {"max-shift-x", "20"},
                    {"max-shift-y", "20"}});
    std::vector<GstBuffer*> out = run_all(s, images);
    const auto m = s.motions();
    const disstab::RigidTransform truth =
        disstab::synth::motion_between(poses[jump_at - 1], poses[jump_at]);
    const double err = std::hypot(m[jump_at].dx - truth.dx_px, m[jump_at].dy - truth.dy_px);
    fail_unless(err < 3.0 || m[jump_at].confidence < 0.5,
                "%s: %.0f px jump measured as (%.1f, %.1f) with confidence %.2f", method,
                truth.dx_px, m[jump_at].dx, m[jump_at].dy, m[jump_at].confidence);
    if (err >= 3.0) {
        const double swing = std::hypot(m[jump_at].correction_x - m[jump_at - 1].correction_x,
                                        m[jump_at].correction_y - m[jump_at - 1].correction_y);
        fail_unless(swing < 8.0, "%s: an unmeasured jump swung the picture by %.1f px", method,
                    swing);
    }
    for (const Motion& x : m)
        fail_unless(
            std::abs(x.correction_x) <= 20.0 + 1e-9 && std::abs(x.correction_y) <= 20.0 + 1e-9,
            "%s: correction (%.1f, %.1f) beyond the limits", method, x.correction_x,
            x.correction_y);
    for (int k = jump_at + 1; k < n; ++k)
        fail_unless(m[k].analysed && m[k].confidence > 0.5,
                    "%s: frame %d after the jump: confidence %.2f", method, k, m[k].confidence);
    unref_all(out);
}
GST_END_TEST;

/// Every frame delivered three times (a 10 fps camera in a 30 fps stream):
/// the repeats measure no motion, the path still follows the camera, and
/// the output holds still while the input does.
GST_START_TEST(test_repeated_frames) {
    const int distinct = 8, repeat = 3;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, 320, 240);
    const Shaky seq = shaky({320, 240}, distinct, false, 3.0, 0.3);
    std::vector<cv::Mat> images;
    for (const cv::Mat& im : seq.images)
        for (int r = 0; r < repeat; ++r) images.push_back(im);
    Stream s(info, {{"post-messages", "true"}});
    std::vector<GstBuffer*> out = run_all(s, images);
    const auto m = s.motions();
    for (size_t k = 1; k < m.size(); ++k)
        if (k % repeat)
            fail_unless(std::hypot(m[k].dx, m[k].dy) < 0.05, "repeat %zu moved (%.2f, %.2f)", k,
                        m[k].dx, m[k].dy);
    const disstab::RigidTransform truth =
        disstab::synth::motion_between(seq.poses[0], seq.poses[distinct - 1]);
    const Motion& last = m.back();
    fail_unless(std::hypot(last.path_x - truth.dx_px, last.path_y - truth.dy_px) < 1.0,
                "path (%.2f, %.2f), camera moved (%.2f, %.2f)", last.path_x, last.path_y,
                truth.dx_px, truth.dy_px);
    unref_all(out);
}
GST_END_TEST;

static Suite* bad_input_suite(void) {
    Suite* s = suite_create("disstab-bad-input");
    TCase* tc = tcase_create("bad-input");
    tcase_set_timeout(tc, 240);
    suite_add_tcase(s, tc);
    const int methods = int(method_nicks().size());
    tcase_add_loop_test(tc, test_too_small_passes_through, 0, G_N_ELEMENTS(kSmall));
    tcase_add_loop_test(tc, test_odd_sizes_analysed, 0, G_N_ELEMENTS(kOdd));
    tcase_add_loop_test(tc, test_padded_strides, 0, G_N_ELEMENTS(kFormats));
    tcase_add_loop_test(tc, test_featureless_frames, 0, methods);
    tcase_add_loop_test(tc, test_noise_frames, 0, methods);
    tcase_add_loop_test(tc, test_flash_frame, 0, methods);
    tcase_add_loop_test(tc, test_scene_cut, 0, 2);
    tcase_add_loop_test(tc, test_huge_motion, 0, methods);
    tcase_add_test(tc, test_repeated_frames);
    return s;
}

GST_CHECK_MAIN(bad_input);
