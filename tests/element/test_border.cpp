// border=..., on the pixels the element outputs for a shaky clip whose
// content never gets as dark as black: black puts the plane's black exactly
// where the correction leaves no source; replicate, reflect, fill-previous
// and crop show no black at all; adaptive-zoom never changes its zoom by
// more than zoom-speed a frame (measured from the `zoom` of each message).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "disstab/compensator.hpp"
#include "element_harness.hpp"
#include "stabilized_output.hpp"

using namespace element_test;

namespace {

const int kW = 320, kH = 240, kFrames = 60;

// Colour clip, every Y between 60 and 200: a Y of 16 can only be border.
const Shaky& clip() {
    static const Shaky s = [] {
        Shaky c = shaky({kW, kH}, kFrames, /*colour=*/true, /*jitter_px=*/6.0, /*jitter_deg=*/0.8);
        for (cv::Mat& m : c.images) m = squeezed(m, 60, 200);
        return c;
    }();
    return s;
}

struct Run {
    std::vector<cv::Mat> luma;
    std::vector<Motion> messages;
};

Run run(std::initializer_list<std::pair<const char*, const char*>> props) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, kW, kH);
    Stream stream(info, props);
    g_object_set(stream.element(), "post-messages", TRUE, NULL);
    std::vector<GstBuffer*> out = run_through(stream, clip().images);
    Run r;
    for (GstBuffer* b : out) r.luma.push_back(planes_of(b, info).at(0));
    unref_all(out);
    r.messages = pop_frame_messages(stream.element());
    fail_unless_equals_int(int(r.luma.size()), kFrames);
    fail_unless_equals_int(int(r.messages.size()), kFrames);
    return r;
}

int count_value(const cv::Mat& m, int v) {
    const cv::Mat eq = m == v;
    return cv::countNonZero(eq);
}

int count_below(const cv::Mat& m, int v) {
    const cv::Mat lt = m < v;
    return cv::countNonZero(lt);
}

}  // namespace

// black: Y = 16 (limited range) exactly where the applied correction has no
// source pixel, and nowhere else; a pixel off the edge of either region may
// go either way (rounding at the edge).
GST_START_TEST(test_black_is_where_no_source_is) {
    const Run r = run({{"border", "black"}});
    int frames_with_black = 0;
    for (int i = 0; i < kFrames; ++i) {
        cv::Mat covered, uncovered, sure_covered, sure_uncovered;
        disstab::coverage_mask(r.messages[i].applied(), {kW, kH}, {}, {kW, kH}, covered);
        uncovered = 255 - covered;
        const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
        cv::erode(covered, sure_covered, k, {-1, -1}, 1, cv::BORDER_REPLICATE);
        cv::erode(uncovered, sure_uncovered, k, {-1, -1}, 1, cv::BORDER_REPLICATE);
        const cv::Mat black = r.luma[i] == 16, content = r.luma[i] != 16;
        fail_unless_equals_int(cv::countNonZero(black & sure_covered), 0);
        fail_unless_equals_int(cv::countNonZero(content & sure_uncovered), 0);
        frames_with_black += cv::countNonZero(sure_uncovered) > 100;
    }
    // the clip's corrections do uncover borders (what the other kinds hide)
    fail_unless(frames_with_black > kFrames / 2, "only %d frames with a border", frames_with_black);
}
GST_END_TEST;

// replicate, reflect, fill-previous: no output pixel darker than the content.
static const char* const kFilling[] = {"replicate", "reflect", "fill-previous"};

GST_START_TEST(test_filling_borders_leave_no_black) {
    const char* border = kFilling[__i__];
    const Run r = run({{"border", border}});
    int corrected = 0;
    for (int i = 0; i < kFrames; ++i) {
        const int dark = count_below(r.luma[i], 58);
        fail_unless(dark == 0, "border=%s frame %d: %d pixels darker than the content (min %g)",
                    border, i, dark, min_value(r.luma[i]));
        corrected += std::hypot(r.messages[i].correction_x, r.messages[i].correction_y) > 2.0;
        fail_unless(r.messages[i].zoom == 1.0, "border=%s zooms", border);
    }
    fail_unless(corrected > kFrames / 2);
}
GST_END_TEST;

// crop with the three limits: the zoom that hides every correction the
// limits allow, from the first frame; no black anywhere.
GST_START_TEST(test_crop_from_limits_hides_every_border) {
    const Run r =
        run({{"border", "crop"}, {"max-shift-x", "8"}, {"max-shift-y", "6"}, {"max-angle", "1"}});
    int limited = 0;
    for (int i = 0; i < kFrames; ++i) {
        fail_unless_equals_int(count_below(r.luma[i], 58), 0);
        fail_unless(r.messages[i].zoom == r.messages[0].zoom, "frame %d zoom %g, first %g", i,
                    r.messages[i].zoom, r.messages[0].zoom);
        limited += r.messages[i].limited;
    }
    std::printf("border=crop from the limits: zoom %.4f, %d frames limited\n", r.messages[0].zoom,
                limited);
    fail_unless(r.messages[0].zoom > 1.04 && r.messages[0].zoom < 1.15, "zoom %g",
                r.messages[0].zoom);
    fail_unless(limited > 0, "the limits never bit: the test does not test them");
}
GST_END_TEST;

// crop zoom-percent=10: the first frame (no correction) is the input
// magnified 1.1x about the centre.
GST_START_TEST(test_crop_percent_magnifies) {
    const Run r = run({{"border", "crop"}, {"zoom-percent", "10"}});
    for (const Motion& m : r.messages)
        fail_unless(std::abs(m.zoom - 1.1) < 1e-12, "zoom %g", m.zoom);
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, kW, kH);
    GstBuffer* in = make_frame(info, clip().images[0]);
    const cv::Mat y = planes_of(in, info).at(0);
    gst_buffer_unref(in);
    const cv::Point2d c((kW - 1) * 0.5, (kH - 1) * 0.5);
    const cv::Matx23d m(1.1, 0, c.x * (1 - 1.1), 0, 1.1, c.y * (1 - 1.1));
    cv::Mat expected;
    cv::warpAffine(y, expected, cv::Mat(m), y.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                   cv::Scalar(16));
    cv::Mat diff;
    cv::absdiff(expected, r.luma[0], diff);
    fail_unless(cv::mean(diff)[0] < 0.6, "mean difference %g", cv::mean(diff)[0]);
    fail_unless_equals_int(count_below(r.luma[0], 58), 0);
}
GST_END_TEST;

// crop, automatic without limits: measured over the first 30 frames, then
// held.
GST_START_TEST(test_crop_automatic_is_held_after_warm_up) {
    const Run r = run({{"border", "crop"}});
    for (int i = 1; i < kFrames; ++i) fail_unless(r.messages[i].zoom >= r.messages[i - 1].zoom);
    for (int i = 40; i < kFrames; ++i) fail_unless(r.messages[i].zoom == r.messages[40].zoom);
    int black = 0;
    for (int i = 40; i < kFrames; ++i) black += count_value(r.luma[i], 16) > 0;
    std::printf(
        "border=crop automatic: zoom %.4f after the warm-up, %d of %d later frames show a border\n",
        r.messages[40].zoom, black, kFrames - 40);
    fail_unless(r.messages[40].zoom > 1.02);
    fail_unless(black <= (kFrames - 40) / 4, "%d frames show a border", black);
}
GST_END_TEST;

// adaptive-zoom: |zoom_n - zoom_n-1| <= zoom-speed / 100, at several speeds;
// fewer border pixels than black.
static const char* const kSpeeds[] = {"0.25", "1", "0.1"};

GST_START_TEST(test_adaptive_zoom_rate_is_bounded) {
    const double speed = g_ascii_strtod(kSpeeds[__i__], nullptr);
    const Run r = run({{"border", "adaptive-zoom"}, {"zoom-speed", kSpeeds[__i__]}});
    const Run black = run({{"border", "black"}});
    double max_step = 0, max_zoom = 1;
    long border_px = 0, black_px = 0;
    for (int i = 0; i < kFrames; ++i) {
        const double prev = i ? r.messages[i - 1].zoom : 1.0;
        max_step = std::max(max_step, std::abs(r.messages[i].zoom - prev));
        max_zoom = std::max(max_zoom, r.messages[i].zoom);
        border_px += count_value(r.luma[i], 16);
        black_px += count_value(black.luma[i], 16);
    }
    std::printf(
        "adaptive-zoom zoom-speed=%s: max |dzoom|/frame %.6f (bound %.6f), largest zoom %.4f, "
        "border pixels %ld (black: %ld)\n",
        kSpeeds[__i__], max_step, speed / 100, max_zoom, border_px, black_px);
    fail_unless(max_step <= speed / 100 + 1e-9, "zoom changed by %g in a frame", max_step);
    fail_unless(max_step >= 0.9 * speed / 100,
                "never zoomed at full speed: the clip does not test the bound");
    fail_unless(border_px < black_px / 2, "border pixels %ld, black %ld", border_px, black_px);
}
GST_END_TEST;

static Suite* border_suite(void) {
    Suite* s = suite_create("disstab-border");
    TCase* tc = tcase_create("border");
    tcase_set_timeout(tc, 240);
    suite_add_tcase(s, tc);
    tcase_add_test(tc, test_black_is_where_no_source_is);
    tcase_add_loop_test(tc, test_filling_borders_leave_no_black, 0, G_N_ELEMENTS(kFilling));
    tcase_add_test(tc, test_crop_from_limits_hides_every_border);
    tcase_add_test(tc, test_crop_percent_magnifies);
    tcase_add_test(tc, test_crop_automatic_is_held_after_warm_up);
    tcase_add_loop_test(tc, test_adaptive_zoom_rate_is_bounded, 0, G_N_ELEMENTS(kSpeeds));
    return s;
}

GST_CHECK_MAIN(border);
