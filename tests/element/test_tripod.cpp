// tripod=true: a static camera with jitter comes out as one still view (the
// reference frame's), measured against the known camera poses and on the
// pixels; a pan that leaves the reference re-anchors, and the view then
// holds the new reference. No frame is held back, whatever lookahead says.
// And rotation=false, the other half of docs/element.md's "Motion models
// and tripod".

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "element_harness.hpp"
#include "stabilized_output.hpp"

using namespace element_test;
using disstab::RigidTransform;

namespace {

const int kW = 320, kH = 240;

struct Clip {
    std::vector<RigidTransform> poses;
    std::vector<cv::Mat> images;
};

// Jitter around a still camera, plus an optional pan from pan_start on.
Clip clip(int n, double pan_px, int pan_start) {
    disstab::synth::SyntheticScene scene({kW, kH}, 23, false, /*margin=*/1.0);
    disstab::synth::ShakeProfile profile;
    profile.jitter_px = 4.0;
    profile.jitter_deg = 0.6;
    profile.seed = 5;
    profile.pan_px_per_frame = {pan_px, 0};
    profile.pan_start_frame = pan_start;
    Clip c;
    c.poses = disstab::synth::camera_path(profile, n);
    for (int i = 0; i < n; ++i) c.images.push_back(scene.render(c.poses[i], i));
    return c;
}

struct Run {
    std::vector<cv::Mat> luma;
    std::vector<Motion> messages;
    int max_held = 0;  // most input frames waiting for their output at once
};

Run run(const Clip& c, std::initializer_list<std::pair<const char*, const char*>> props) {
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, kW, kH);
    Stream stream(info, props);
    g_object_set(stream.element(), "post-messages", TRUE, NULL);
    Run r;
    std::vector<GstBuffer*> out;
    for (size_t i = 0; i < c.images.size(); ++i) {
        stream.push(c.images[i], i);
        std::vector<GstBuffer*> now = stream.pull_all();
        out.insert(out.end(), now.begin(), now.end());
        r.max_held = std::max(r.max_held, int(i + 1 - out.size()));
    }
    std::vector<GstBuffer*> rest = stream.finish();
    out.insert(out.end(), rest.begin(), rest.end());
    for (GstBuffer* b : out) r.luma.push_back(planes_of(b, info).at(0));
    unref_all(out);
    r.messages = pop_frame_messages(stream.element());
    fail_unless_equals_int(int(r.messages.size()), int(c.images.size()));
    return r;
}

// How far the output's view of the scene is from `reference` (a camera
// pose): the correction applied on top of the frame's pose, against it.
// Translation in px at the frame centre, angle in degrees.
void view_error(const Motion& m, const RigidTransform& pose, const RigidTransform& reference,
                double& px, double& deg) {
    const RigidTransform shown = disstab::compose(m.correction(), pose);
    const RigidTransform diff = disstab::compose(shown, disstab::inverse(reference));
    px = std::hypot(diff.dx_px, diff.dy_px);
    deg = std::abs(disstab::deg_from_rad(diff.angle_rad));
}

double mean_abs_difference(const cv::Mat& a, const cv::Mat& b) {
    const cv::Rect inner(40, 40, kW - 80, kH - 80);
    cv::Mat d;
    cv::absdiff(a(inner), b(inner), d);
    return cv::mean(d)[0];
}

}  // namespace

// The still camera: every output shows frame 0's view within 0.25 px and
// 0.05 deg; the default smoother (a path, not a lock) does not.
GST_START_TEST(test_tripod_holds_a_static_view) {
    const Clip c = clip(50, 0.0, 0);
    const Run tripod = run(c, {{"tripod", "true"}, {"lookahead", "5"}});
    const Run smooth = run(c, {});
    double worst_px = 0, worst_deg = 0, smooth_px = 0, rms_in = 0, rms_out = 0;
    for (size_t i = 0; i < c.poses.size(); ++i) {
        double px = 0, deg = 0;
        view_error(tripod.messages[i], c.poses[i], c.poses[0], px, deg);
        worst_px = std::max(worst_px, px);
        worst_deg = std::max(worst_deg, deg);
        view_error(smooth.messages[i], c.poses[i], c.poses[0], px, deg);
        smooth_px = std::max(smooth_px, px);
        fail_unless(!tripod.messages[i].reanchored || i == 0,
                    "re-anchored at frame %zu without a reason", i);
        if (i > 0) {
            rms_in += mean_abs_difference(c.images[i], c.images[0]);
            rms_out += mean_abs_difference(tripod.luma[i], tripod.luma[0]);
        }
    }
    const double n = double(c.poses.size() - 1);
    std::printf(
        "tripod: worst view error %.3f px %.4f deg (kalman: %.2f px); mean |frame - frame 0| "
        "in %.2f, out %.2f grey levels\n",
        worst_px, worst_deg, smooth_px, rms_in / n, rms_out / n);
    fail_unless(worst_px < 0.25, "tripod view moved by %g px", worst_px);
    fail_unless(worst_deg < 0.05, "tripod view turned by %g deg", worst_deg);
    fail_unless(smooth_px > 1.0,
                "the smoother holds the view as well (%g px): the test cannot fail", smooth_px);
    fail_unless(rms_out / n < 0.25 * rms_in / n, "pixels: out %g, in %g", rms_out / n, rms_in / n);
    fail_unless_equals_int(tripod.max_held, 0);  // latency 0 despite lookahead=5
    fail_unless(tripod.messages[0].reanchored);
}
GST_END_TEST;

// A pan of 4 px a frame from frame 10 on leaves the reference (20% of
// 240 px = 48 px) every ~12 frames: it re-anchors, the view jumps to the
// new reference and holds it until the next.
GST_START_TEST(test_tripod_reanchors_when_the_view_is_lost) {
    const Clip c = clip(60, 4.0, 10);
    const Run r = run(c, {{"tripod", "true"}});
    int reanchors = 0, anchor = 0;
    double worst_px = 0;
    for (size_t i = 0; i < c.poses.size(); ++i) {
        if (r.messages[i].reanchored) {
            if (i > 0) ++reanchors;
            anchor = int(i);
            // the new reference is shown as it is
            fail_unless(std::abs(r.messages[i].correction_x) < 1e-9 &&
                            std::abs(r.messages[i].correction_y) < 1e-9,
                        "frame %zu re-anchored with a correction", i);
        }
        double px = 0, deg = 0;
        view_error(r.messages[i], c.poses[i], c.poses[anchor], px, deg);
        worst_px = std::max(worst_px, px);
    }
    std::printf(
        "tripod with a pan: %d re-anchors, worst view error against the current reference %.3f "
        "px\n",
        reanchors, worst_px);
    fail_unless(reanchors >= 2 && reanchors <= 8, "%d re-anchors", reanchors);
    fail_unless(worst_px < 0.4, "view error %g px", worst_px);
}
GST_END_TEST;

// rotation=false (motion-model=translation): the camera rolls, the messages
// report no rotation at all and the correction has none; the translation
// still follows the camera. The alias reads back and turns back to rigid.
GST_START_TEST(test_rotation_false_corrects_translation_only) {
    const Clip c = clip(30, 0.0, 0);
    const Run r = run(c, {{"rotation", "false"}, {"smoother", "none"}});
    double worst_px = 0;
    for (size_t i = 1; i < c.poses.size(); ++i) {
        const Motion& m = r.messages[i];
        fail_unless(m.dtheta == 0.0 && m.path_theta == 0.0 && m.correction_theta == 0.0,
                    "frame %zu: rotation %g %g %g", i, m.dtheta, m.path_theta, m.correction_theta);
        const RigidTransform truth = disstab::synth::motion_between(c.poses[i - 1], c.poses[i]);
        worst_px = std::max(worst_px, std::hypot(m.dx - truth.dx_px, m.dy - truth.dy_px));
    }
    std::printf("rotation=false: worst translation error %.3f px under a %.1f deg RMS roll\n",
                worst_px, 0.6);
    fail_unless(worst_px < 0.15, "translation error %g px", worst_px);

    GstElement* e = gst_element_factory_make("disstab", nullptr);
    gboolean rotation = TRUE;
    gint model = -1;
    g_object_set(e, "rotation", FALSE, NULL);
    g_object_get(e, "rotation", &rotation, "motion-model", &model, NULL);
    fail_unless(!rotation && model == 0, "rotation=false: rotation %d, motion-model %d", rotation,
                model);
    g_object_set(e, "motion-model", 2, NULL);  // similarity
    g_object_set(e, "rotation", TRUE, NULL);
    g_object_get(e, "motion-model", &model, NULL);
    fail_unless_equals_int(model, 2);  // true leaves similarity alone
    g_object_set(e, "motion-model", 0, "rotation", TRUE, NULL);
    g_object_get(e, "motion-model", &model, NULL);
    fail_unless_equals_int(model, 1);  // and turns translation into rigid
    gst_object_unref(e);
}
GST_END_TEST;

static Suite* tripod_suite(void) {
    Suite* s = suite_create("disstab-tripod");
    TCase* tc = tcase_create("tripod");
    tcase_set_timeout(tc, 240);
    suite_add_tcase(s, tc);
    tcase_add_test(tc, test_tripod_holds_a_static_view);
    tcase_add_test(tc, test_tripod_reanchors_when_the_view_is_lost);
    tcase_add_test(tc, test_rotation_false_corrects_translation_only);
    return s;
}

GST_CHECK_MAIN(tripod);
