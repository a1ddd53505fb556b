// The GstVideoAffineTransformationMeta on every output buffer: its matrix
// maps a point of the raw input frame to where that point is in the
// stabilized output, within 0.5 px, measured on the pixels (bright dots
// drawn into the input, found again in the output), after downstream
// elements (queue, identity, videoconvert); with rotation and zoom; and it
// replaces upstream's affine meta instead of adding a second one.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "element_harness.hpp"
#include "stabilized_output.hpp"

using namespace element_test;

namespace {

const int kW = 320, kH = 240, kFrames = 30;

// Dots drawn at fixed raw-frame positions: interior points, away from the
// centre so that a rotation or zoom moves them differently.
const std::vector<cv::Point2d>& dots() {
    static const std::vector<cv::Point2d> d = {
        {60.3, 50.7}, {255.5, 48.2}, {160.0, 120.0}, {70.8, 190.4}, {250.2, 185.6}};
    return d;
}

// A darkened shaky clip (0..100) with bright Gaussian dots (150 above it)
// on top.
const Shaky& clip() {
    static const Shaky s = [] {
        Shaky c = shaky({kW, kH}, kFrames, false, 5.0, 0.8, 41);
        for (cv::Mat& m : c.images) {
            cv::Mat f;
            squeezed(m, 0, 100).convertTo(f, CV_32F);
            for (int y = 0; y < kH; ++y)
                for (int x = 0; x < kW; ++x)
                    for (const cv::Point2d& p : dots()) {
                        const double r2 = (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y);
                        if (r2 < 64)
                            f.at<float>(y, x) += float(150.0 * std::exp(-r2 / (2 * 1.6 * 1.6)));
                    }
            f.convertTo(m, CV_8U);
        }
        return c;
    }();
    return s;
}

// The meta's matrix applied to a pixel point (pixel centres at integers, y
// down) in the meta's normalised space (0..1, y up).
cv::Point2d apply_meta(const GstVideoAffineTransformationMeta* meta, const cv::Point2d& p) {
    const double v[4] = {(p.x + 0.5) / kW, 1.0 - (p.y + 0.5) / kH, 0.0, 1.0};
    double out[4] = {0, 0, 0, 0};
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) out[r] += meta->matrix[4 * c + r] * v[c];
    return {out[0] * kW - 0.5, (1.0 - out[1]) * kH - 0.5};
}

// The centroid of the bright dot near `guess` (pixels above the background).
bool find_dot(const cv::Mat& y, const cv::Point2d& guess, cv::Point2d& found) {
    const int cx = int(std::lround(guess.x)), cy = int(std::lround(guess.y));
    double sw = 0, sx = 0, sy = 0;
    for (int yy = cy - 6; yy <= cy + 6; ++yy)
        for (int xx = cx - 6; xx <= cx + 6; ++xx) {
            if (xx < 0 || yy < 0 || xx >= y.cols || yy >= y.rows) return false;
            const double w = std::max(0.0, double(y.at<uchar>(yy, xx)) - 115.0);
            sw += w;
            sx += w * xx;
            sy += w * yy;
        }
    if (sw < 200) return false;
    found = {sx / sw, sy / sw};
    return true;
}

int count_affine_metas(GstBuffer* b) {
    gpointer state = nullptr;
    int n = 0;
    while (GstMeta* m = gst_buffer_iterate_meta(b, &state))
        n += m->info->api == GST_VIDEO_AFFINE_TRANSFORMATION_META_API_TYPE;
    return n;
}

struct Check {
    double worst_px = 0;     // meta prediction against the dot found
    double identity_px = 0;  // what assuming no warp would be off by
    int dots = 0;
};

// Runs the clip through `launch` (disstab first) and checks each output.
Check run(const char* launch, GstVideoFormat out_format = GST_VIDEO_FORMAT_GRAY8) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, kW, kH);
    const GstVideoInfo out_info = video_info(out_format, kW, kH);
    GstHarness* h = gst_harness_new_parse(launch);
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    gst_harness_set_src_caps(h, gst_video_info_to_caps(&info));
    for (int i = 0; i < kFrames; ++i) {
        GstBuffer* b = make_frame(info, clip().images[i]);
        stamp(b, i);
        fail_unless_equals_int(gst_harness_push(h, b), GST_FLOW_OK);
    }
    fail_unless(gst_harness_push_event(h, gst_event_new_eos()));
    Check c;
    for (int i = 0; i < kFrames; ++i) {
        GstBuffer* b = gst_harness_pull(h);
        fail_unless(b != nullptr, "%s: frame %d did not come out", launch, i);
        const GstVideoAffineTransformationMeta* meta =
            gst_buffer_get_video_affine_transformation_meta(b);
        fail_unless(meta != nullptr, "%s: frame %d has no affine meta", launch, i);
        fail_unless_equals_int(count_affine_metas(b), 1);
        const cv::Mat y = planes_of(b, out_info).at(0);
        for (const cv::Point2d& d : dots()) {
            // The dot as measured in the input (the texture under it biases
            // a centroid; it moves with the dot, so the bias cancels).
            cv::Point2d p, found;
            fail_unless(find_dot(clip().images[i], d, p));
            const cv::Point2d q = apply_meta(meta, p);
            if (!find_dot(y, q, found)) continue;  // pushed out of the frame
            ++c.dots;
            c.worst_px = std::max(c.worst_px, std::hypot(found.x - q.x, found.y - q.y));
            c.identity_px = std::max(c.identity_px, std::hypot(found.x - p.x, found.y - p.y));
        }
        gst_buffer_unref(b);
    }
    const std::vector<Motion> messages = pop_frame_messages(h->element);
    double confidence = messages.empty() ? -1.0 : 0.0;  // -1: post-messages=false
    for (const Motion& m : messages) confidence += m.confidence / messages.size();
    gst_element_set_bus(h->element, nullptr);
    gst_object_unref(bus);
    gst_harness_teardown(h);
    std::printf(
        "%s: meta vs dots worst %.3f px over %d dots (no warp assumed: %.2f px; mean confidence "
        "%.2f)\n",
        launch, c.worst_px, c.dots, c.identity_px, confidence);
    return c;
}

}  // namespace

static const char* const kPipelines[] = {
    "disstab post-messages=true ! queue ! identity",
    "disstab border=crop zoom-percent=10 ! identity",
    "disstab post-messages=true method=harris border=adaptive-zoom zoom-speed=2 ! queue",
    "disstab smoother=moving-average lookahead=4 border=reflect ! queue ! identity",
};

GST_START_TEST(test_meta_maps_raw_to_stabilized) {
    const Check c = run(kPipelines[__i__]);
    fail_unless(c.dots >= kFrames * 3, "%s: found only %d dots", kPipelines[__i__], c.dots);
    fail_unless(c.worst_px < 0.5, "%s: the meta is off by %g px", kPipelines[__i__], c.worst_px);
    fail_unless(c.identity_px > 3.0,
                "%s: the output is hardly warped (%g px): the test cannot fail", kPipelines[__i__],
                c.identity_px);
}
GST_END_TEST;

// Through a format conversion too (the meta is tagged "video" only, so
// video filters copy it).
GST_START_TEST(test_meta_survives_videoconvert) {
    const Check c = run("disstab ! videoconvert ! capsfilter caps=video/x-raw,format=I420",
                        GST_VIDEO_FORMAT_I420);
    fail_unless(c.dots >= kFrames * 3);
    fail_unless(c.worst_px < 0.6, "the meta is off by %g px", c.worst_px);
}
GST_END_TEST;

// An upstream affine meta describes the frame before the warp: the output
// carries ours only. An unwarped first frame carries the identity.
GST_START_TEST(test_upstream_meta_is_replaced) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, kW, kH);
    Stream stream(info, {{"border", "black"}, {"crop-budget", "0"}});
    for (int i = 0; i < 5; ++i) {
        GstBuffer* b = stream.frame(clip().images[i], i);
        GstVideoAffineTransformationMeta* up = gst_buffer_add_video_affine_transformation_meta(b);
        up->matrix[0] = 2.0f;  // a scale no correction has
        fail_unless_equals_int(stream.push_buffer(b), GST_FLOW_OK);
    }
    std::vector<GstBuffer*> out = stream.finish();
    fail_unless_equals_int(int(out.size()), 5);
    for (size_t i = 0; i < out.size(); ++i) {
        fail_unless_equals_int(count_affine_metas(out[i]), 1);
        const GstVideoAffineTransformationMeta* m =
            gst_buffer_get_video_affine_transformation_meta(out[i]);
        fail_unless(std::abs(m->matrix[0] - 2.0f) > 0.5f, "frame %zu kept upstream's matrix", i);
        if (i == 0)
            for (int k = 0; k < 16; ++k)
                fail_unless(m->matrix[k] == ((k % 5) == 0 ? 1.0f : 0.0f), "frame 0 matrix[%d] = %g",
                            k, m->matrix[k]);
    }
    unref_all(out);
}
GST_END_TEST;

static Suite* meta_suite(void) {
    Suite* s = suite_create("disstab-meta");
    TCase* tc = tcase_create("meta");
    tcase_set_timeout(tc, 240);
    suite_add_tcase(s, tc);
    tcase_add_loop_test(tc, test_meta_maps_raw_to_stabilized, 0, G_N_ELEMENTS(kPipelines));
    tcase_add_test(tc, test_meta_survives_videoconvert);
    tcase_add_test(tc, test_upstream_meta_is_replaced);
    return s;
}

GST_CHECK_MAIN(meta);
