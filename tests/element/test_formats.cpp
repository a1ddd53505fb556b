// Every format of the template through a real pipeline (appsrc ! disstab !
// appsink), pixel-checked (issue 15): each component of each frame is a
// smooth random texture moved by a known whole-pixel shift, written into
// the format's own layout at its own depth by a writer that knows nothing
// but GstVideoFormatInfo. With tripod=true every output frame must be the
// first frame again: each component is compared, in its own plane and at
// its own depth, with the first frame's, away from the uncovered border
// (border=black named, so that no default zoom enters the comparison).
// The input frames themselves differ from the first by far more than the
// tolerance, so a warp that is wrong, or missing, fails.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/check/gstcheck.h>
#include <gst/video/video.h>

namespace {

constexpr int kWidth = 320, kHeight = 240;
constexpr int kMargin = 24;  // full-resolution pixels left out at each edge (shifts are 8 at most)

// Whole-pixel shifts of the content, multiples of 4 across and 2 down, so
// that every subsampled plane (4:1:1 too) moves by whole samples.
const cv::Point kShifts[] = {{0, 0}, {4, -2}, {8, 2}, {-4, 4}, {-8, -2}, {4, 2}, {0, -4}, {-4, 0}};

const GstVideoFormat kFormats[] = {
    // the formats of issue 15
    GST_VIDEO_FORMAT_YUY2,
    GST_VIDEO_FORMAT_UYVY,
    GST_VIDEO_FORMAT_NV21,
    GST_VIDEO_FORMAT_Y42B,
    GST_VIDEO_FORMAT_Y444,
    GST_VIDEO_FORMAT_RGB,
    GST_VIDEO_FORMAT_BGR,
    GST_VIDEO_FORMAT_I420_10LE,
    GST_VIDEO_FORMAT_P010_10LE,
    // the cheap others
    GST_VIDEO_FORMAT_YVYU,
    GST_VIDEO_FORMAT_YV12,
    GST_VIDEO_FORMAT_NV16,
    GST_VIDEO_FORMAT_NV61,
    GST_VIDEO_FORMAT_NV24,
    GST_VIDEO_FORMAT_Y41B,
    GST_VIDEO_FORMAT_I422_10LE,
    GST_VIDEO_FORMAT_Y444_10LE,
    GST_VIDEO_FORMAT_GRAY16_LE,
    // the formats from before, through the same check
    GST_VIDEO_FORMAT_I420,
    GST_VIDEO_FORMAT_NV12,
    GST_VIDEO_FORMAT_GRAY8,
    GST_VIDEO_FORMAT_RGBA,
    GST_VIDEO_FORMAT_BGRA,
    GST_VIDEO_FORMAT_RGBx,
    GST_VIDEO_FORMAT_BGRx,
};

/// A smooth random texture in 0.15..0.85, larger than the frame by the
/// largest shift: blurred noise, different for every component.
cv::Mat texture(int seed) {
    cv::Mat t(kHeight + 2 * kMargin, kWidth + 2 * kMargin, CV_32F);
    cv::RNG rng(std::uint64_t(0x5eed + 977 * seed));
    rng.fill(t, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::GaussianBlur(t, t, cv::Size(), 2.5);
    cv::normalize(t, t, 0.15, 0.85, cv::NORM_MINMAX);
    return t;
}

/// Component c of a frame whose content moved by `shift`, at the
/// component's resolution: the full-resolution texture averaged over each
/// sample's footprint (so a sample's centre is where the element's warp
/// puts it), in 0..1.
cv::Mat component(const cv::Mat& tex, cv::Point shift, const GstVideoInfo& info, guint c) {
    const cv::Mat full = tex(cv::Rect(kMargin - shift.x, kMargin - shift.y, kWidth, kHeight));
    const int w = GST_VIDEO_INFO_COMP_WIDTH(&info, c), h = GST_VIDEO_INFO_COMP_HEIGHT(&info, c);
    if (w == kWidth && h == kHeight) return full.clone();
    cv::Mat small;
    cv::resize(full, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    return small;
}

/// Where sample (x, y) of component c lives in a mapped frame.
guint8* sample(GstVideoFrame* f, guint c, int x, int y) {
    const GstVideoFormatInfo* fi = f->info.finfo;
    const guint p = GST_VIDEO_FORMAT_INFO_PLANE(fi, c);
    // GStreamer 1.22 counts P010_10LE's V offset in samples (1), every
    // other offset in bytes
    int offset = GST_VIDEO_FORMAT_INFO_POFFSET(fi, c);
    if (GST_VIDEO_FORMAT_INFO_DEPTH(fi, c) > 8 && offset % 2 != 0) offset *= 2;
    return static_cast<guint8*>(GST_VIDEO_FRAME_PLANE_DATA(f, p)) +
           y * GST_VIDEO_FRAME_PLANE_STRIDE(f, p) + x * GST_VIDEO_FORMAT_INFO_PSTRIDE(fi, c) +
           offset;
}

double max_value(const GstVideoFormatInfo* fi, guint c) {
    return double((1u << GST_VIDEO_FORMAT_INFO_DEPTH(fi, c)) - 1);
}

unsigned read_sample(GstVideoFrame* f, guint c, int x, int y) {
    const GstVideoFormatInfo* fi = f->info.finfo;
    const guint8* s = sample(f, c, x, y);
    if (GST_VIDEO_FORMAT_INFO_DEPTH(fi, c) == 8) return *s;
    const unsigned word = unsigned(s[0]) | unsigned(s[1]) << 8;  // the _LE formats
    return word >> GST_VIDEO_FORMAT_INFO_SHIFT(fi, c);
}

void write_sample(GstVideoFrame* f, guint c, int x, int y, unsigned v) {
    const GstVideoFormatInfo* fi = f->info.finfo;
    guint8* s = sample(f, c, x, y);
    if (GST_VIDEO_FORMAT_INFO_DEPTH(fi, c) == 8) {
        *s = guint8(v);
        return;
    }
    const unsigned word = v << GST_VIDEO_FORMAT_INFO_SHIFT(fi, c);
    s[0] = guint8(word & 0xff);
    s[1] = guint8(word >> 8);
}

bool has_padding(const GstVideoInfo& info) {
    // RGBx/BGRx: the x byte is not a component; the element sets it to 255
    return GST_VIDEO_INFO_FORMAT(&info) == GST_VIDEO_FORMAT_RGBx ||
           GST_VIDEO_INFO_FORMAT(&info) == GST_VIDEO_FORMAT_BGRx;
}

GstBuffer* make_frame(const GstVideoInfo& info, const std::vector<cv::Mat>& tex, cv::Point shift,
                      int index) {
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
    GstVideoFrame f;
    fail_unless(gst_video_frame_map(&f, const_cast<GstVideoInfo*>(&info), buf, GST_MAP_WRITE));
    for (guint p = 0; p < GST_VIDEO_INFO_N_PLANES(&info); ++p)  // padding bytes
        std::memset(GST_VIDEO_FRAME_PLANE_DATA(&f, p), 255,
                    GST_VIDEO_FRAME_PLANE_STRIDE(&f, p) * GST_VIDEO_INFO_COMP_HEIGHT(&info, p));
    for (guint c = 0; c < GST_VIDEO_INFO_N_COMPONENTS(&info); ++c) {
        const double top = max_value(info.finfo, c);
        const cv::Mat values =
            c == GST_VIDEO_COMP_A ? cv::Mat() : component(tex[c], shift, info, c);
        for (int y = 0; y < GST_VIDEO_INFO_COMP_HEIGHT(&info, c); ++y)
            for (int x = 0; x < GST_VIDEO_INFO_COMP_WIDTH(&info, c); ++x)
                write_sample(&f, c, x, y,
                             c == GST_VIDEO_COMP_A
                                 ? unsigned(top)
                                 : unsigned(std::lround(values.at<float>(y, x) * top)));
    }
    gst_video_frame_unmap(&f);
    GST_BUFFER_PTS(buf) = gst_util_uint64_scale(index, GST_SECOND, 30);
    GST_BUFFER_DURATION(buf) = gst_util_uint64_scale(1, GST_SECOND, 30);
    return buf;
}

struct Difference {
    double mean = 0;       // in the component's own units
    double mean_8bit = 0;  // ... and in 8-bit levels
    double max_8bit = 0;
};

/// Component c of two frames compared away from the border.
Difference compare(GstVideoFrame* a, GstVideoFrame* b, guint c) {
    const GstVideoInfo& info = a->info;
    const int w = GST_VIDEO_INFO_COMP_WIDTH(&info, c), h = GST_VIDEO_INFO_COMP_HEIGHT(&info, c);
    const int mx = kMargin * w / kWidth, my = kMargin * h / kHeight;
    const double level = max_value(info.finfo, c) / 255.0;
    Difference d;
    long n = 0;
    for (int y = my; y < h - my; ++y)
        for (int x = mx; x < w - mx; ++x) {
            const double e =
                std::abs(double(read_sample(a, c, x, y)) - double(read_sample(b, c, x, y)));
            d.mean += e;
            d.max_8bit = std::max(d.max_8bit, e / level);
            ++n;
        }
    d.mean /= double(n);
    d.mean_8bit = d.mean / level;
    return d;
}

/// MSB-aligned samples (P010) keep their low bits zero; alpha and RGBx's
/// x byte stay 255.
void check_bits(GstVideoFrame* f, const char* name) {
    const GstVideoInfo& info = f->info;
    for (guint c = 0; c < GST_VIDEO_INFO_N_COMPONENTS(&info); ++c) {
        if (c == GST_VIDEO_COMP_A)  // opaque, the border too
            for (int y = 0; y < kHeight; ++y)
                for (int x = 0; x < kWidth; ++x)
                    fail_unless_equals_int(read_sample(f, c, x, y), 255);
        const guint shift = GST_VIDEO_FORMAT_INFO_SHIFT(info.finfo, c);
        if (shift == 0) continue;
        for (int y = 0; y < GST_VIDEO_INFO_COMP_HEIGHT(&info, c); ++y)
            for (int x = 0; x < GST_VIDEO_INFO_COMP_WIDTH(&info, c); ++x)
                fail_unless((sample(f, c, x, y)[0] & ((1u << shift) - 1)) == 0,
                            "%s: low bits set at %d,%d", name, x, y);
    }
    if (!has_padding(info)) return;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const guint8* px = static_cast<guint8*>(GST_VIDEO_FRAME_PLANE_DATA(f, 0)) +
                               y * GST_VIDEO_FRAME_PLANE_STRIDE(f, 0) + 4 * x;
            fail_unless_equals_int(px[3], 255);
        }
}

}  // namespace

GST_START_TEST(test_format_pixels) {
    const GstVideoFormat format = kFormats[__i__];
    const char* name = gst_video_format_to_string(format);
    GstVideoInfo info;
    gst_video_info_set_format(&info, format, kWidth, kHeight);
    GST_VIDEO_INFO_FPS_N(&info) = 30;
    GST_VIDEO_INFO_FPS_D(&info) = 1;
    std::vector<cv::Mat> tex;
    for (guint c = 0; c < GST_VIDEO_INFO_N_COMPONENTS(&info); ++c) tex.push_back(texture(int(c)));

    GError* err = nullptr;
    GstElement* pipeline = gst_parse_launch(
        "appsrc name=src format=time ! disstab tripod=true method=phase border=black ! appsink "
        "name=sink sync=false",
        &err);
    fail_unless(pipeline && !err, "%s", err ? err->message : "");
    GstElement* src = gst_bin_get_by_name(GST_BIN(pipeline), "src");
    GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), "sink");
    GstCaps* caps = gst_video_info_to_caps(&info);
    g_object_set(src, "caps", caps, nullptr);
    gst_caps_unref(caps);
    fail_unless(gst_element_set_state(pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);

    const int n = int(G_N_ELEMENTS(kShifts));
    std::vector<GstBuffer*> inputs;
    for (int i = 0; i < n; ++i) {
        inputs.push_back(make_frame(info, tex, kShifts[i], i));
        fail_unless_equals_int(
            gst_app_src_push_buffer(GST_APP_SRC(src), gst_buffer_ref(inputs.back())), GST_FLOW_OK);
    }
    gst_app_src_end_of_stream(GST_APP_SRC(src));

    std::vector<GstBuffer*> outputs;
    while (GstSample* s = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 10 * GST_SECOND)) {
        outputs.push_back(gst_buffer_ref(gst_sample_get_buffer(s)));
        gst_sample_unref(s);
    }
    GstBus* bus = gst_element_get_bus(pipeline);
    GstMessage* error = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    fail_unless(error == nullptr, "%s: the pipeline failed", name);
    gst_object_unref(bus);
    fail_unless_equals_int(outputs.size(), n);

    GstVideoFrame first;
    fail_unless(gst_video_frame_map(&first, &info, inputs[0], GST_MAP_READ));
    for (int i = 1; i < n; ++i) {
        GstVideoFrame in, out;
        fail_unless(gst_video_frame_map(&in, &info, inputs[i], GST_MAP_READ));
        fail_unless(gst_video_frame_map(&out, &info, outputs[i], GST_MAP_READ));
        for (guint c = 0; c < GST_VIDEO_INFO_N_COMPONENTS(&info); ++c) {
            if (c == GST_VIDEO_COMP_A) continue;  // opaque throughout: checked below
            const Difference moved = compare(&in, &first, c), left = compare(&out, &first, c);
            // the content moved: the check below can fail
            fail_unless(moved.mean_8bit > 5.0,
                        "%s frame %d component %u: input differs by %.2f only", name, i, c,
                        moved.mean_8bit);
            // the warp put it back, in every plane, at the plane's own depth
            fail_unless(left.mean_8bit < 1.0 && left.max_8bit < 12.0,
                        "%s frame %d component %u: output differs from the first frame by %.3f on "
                        "average, %.1f "
                        "at most (8-bit levels); the input by %.2f",
                        name, i, c, left.mean_8bit, left.max_8bit, moved.mean_8bit);
            // deeper samples are not cut to 8 bits on the way: that alone
            // would leave a quarter of a level on average
            if (GST_VIDEO_FORMAT_INFO_DEPTH(info.finfo, c) > 8)
                fail_unless(left.mean_8bit < 0.1,
                            "%s frame %d component %u: %.3f 8-bit levels off at %u bits", name, i,
                            c, left.mean_8bit, GST_VIDEO_FORMAT_INFO_DEPTH(info.finfo, c));
        }
        check_bits(&out, name);
        gst_video_frame_unmap(&in);
        gst_video_frame_unmap(&out);
    }
    gst_video_frame_unmap(&first);

    for (GstBuffer* b : inputs) gst_buffer_unref(b);
    for (GstBuffer* b : outputs) gst_buffer_unref(b);
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(src);
    gst_object_unref(sink);
    gst_object_unref(pipeline);
}
GST_END_TEST;

static Suite* formats_suite(void) {
    Suite* s = suite_create("disstab-formats");
    TCase* tc = tcase_create("formats");
    tcase_set_timeout(tc, 120);
    suite_add_tcase(s, tc);
    tcase_add_loop_test(tc, test_format_pixels, 0, G_N_ELEMENTS(kFormats));
    return s;
}

GST_CHECK_MAIN(formats);
