// Issue 12 through the element: the hard scenes of the core test
// (tests/core/hard_scene_frames.hpp) pushed as GRAY8 buffers into disstab,
// every method at its defaults, judged on the bus messages against the
// camera's true motion: the 50% object on a plain background is left
// alone, and on weak texture what cannot be measured is reported as such
// (confidence) and not warped by.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "element_harness.hpp"
#include "hard_scene_frames.hpp"
#include "stabilized_output.hpp"
#include "video_frames.hpp"

using namespace element_test;
using disstab::RigidTransform;

namespace {

const int kW = 640, kH = 480;
const char* const kMethods[] = {"kmeans", "block", "phase", "harris", "anisotropy"};

struct Run {
    std::vector<RigidTransform> poses;
    std::vector<Motion> messages;
};

Run run(const disstab::test::HardScene& scene, const char* method) {
    Run r;
    const std::vector<cv::Mat> frames = disstab::test::render_hard_scene(scene, {kW, kH}, r.poses);
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_GRAY8, kW, kH);
    Stream stream(info, {{"method", method}});
    g_object_set(stream.element(), "post-messages", TRUE, NULL);
    std::vector<GstBuffer*> out;
    for (size_t i = 0; i < frames.size(); ++i) {
        stream.push(frames[i], i);
        std::vector<GstBuffer*> now = stream.pull_all();
        out.insert(out.end(), now.begin(), now.end());
    }
    std::vector<GstBuffer*> rest = stream.finish();
    out.insert(out.end(), rest.begin(), rest.end());
    fail_unless_equals_int(int(out.size()), int(frames.size()));
    unref_all(out);
    r.messages = pop_frame_messages(stream.element());
    fail_unless_equals_int(int(r.messages.size()), int(frames.size()));
    for (const Motion& m : r.messages)
        fail_unless(m.confidence >= 0.0 && m.confidence <= 1.0, "confidence %g", m.confidence);
    return r;
}

double motion_error_rms(const Run& r) {
    double s = 0;
    for (size_t i = 1; i < r.poses.size(); ++i) {
        const RigidTransform t = disstab::synth::motion_between(r.poses[i - 1], r.poses[i]);
        s += std::pow(r.messages[i].dx - t.dx_px, 2) + std::pow(r.messages[i].dy - t.dy_px, 2);
    }
    return std::sqrt(s / std::max<size_t>(1, r.poses.size() - 1));
}

}  // namespace

// 640x480 (analysed at 320x240): 0.24-0.25 px RMS for every method, within
// issue 12's 0.3 px for kmeans; without the border check
// (src/trust/border_probe.hpp) every method follows the object, 4-5 px
// (tests/core/test_hard_scenes.cpp).
GST_START_TEST(test_every_method_leaves_the_large_object_alone) {
    for (const char* m : kMethods) {
        const Run r = run(disstab::test::large_object_on_plain(), m);
        const double err = motion_error_rms(r);
        double mean_conf = 0;
        for (const Motion& msg : r.messages) mean_conf += msg.confidence / r.messages.size();
        std::printf("large object, %-10s motion error %.2f px RMS, mean confidence %.2f\n", m, err,
                    mean_conf);
        const double tolerance_px = std::strcmp(m, "kmeans") == 0 ? 0.3 : 0.4;
        fail_unless(err <= tolerance_px, "%s: motion error %g px RMS", m, err);
        fail_unless(mean_conf >= 0.3, "%s: mean confidence %g", m, mean_conf);
    }
}
GST_END_TEST;

// Weak texture: a method that measures it is accurate (kmeans and block
// must: they gate the frame's texture against its noise); one that
// cannot says so in the confidence, and the picture is not
// warped: no correction beyond a fraction of a pixel. (Before a weak
// estimate after a frame without one was discounted, block put single
// jumps of 7 px into the path at confidence 0.11-0.15: 6.3 px of
// correction out of nothing.)
GST_START_TEST(test_weak_texture_is_measured_or_left_alone) {
    for (const char* m : kMethods) {
        const Run r = run(disstab::test::weak_texture(), m);
        const double err = motion_error_rms(r);
        double worst_correction = 0, mean_conf = 0;
        for (const Motion& msg : r.messages) {
            worst_correction = std::max(worst_correction, msg.correction_shift());
            mean_conf += msg.confidence / r.messages.size();
        }
        std::printf(
            "weak texture, %-10s motion error %.2f px RMS, mean confidence %.2f, worst correction "
            "%.2f px\n",
            m, err, mean_conf, worst_correction);
        if (std::strcmp(m, "kmeans") == 0 || std::strcmp(m, "block") == 0)
            fail_unless(err <= 0.3, "%s: motion error %g px", m, err);
        if (err > 0.3)
            fail_unless(mean_conf < 0.1 && worst_correction < 0.5,
                        "%s: motion error %g px but confidence %g, correction up to %g px", m, err,
                        mean_conf, worst_correction);
    }
}
GST_END_TEST;

static Suite* hard_scenes_suite(void) {
    Suite* s = suite_create("disstab-hard-scenes");
    TCase* tc = tcase_create("hard-scenes");
    tcase_set_timeout(tc, 240);
    suite_add_tcase(s, tc);
    tcase_add_test(tc, test_every_method_leaves_the_large_object_alone);
    tcase_add_test(tc, test_weak_texture_is_measured_or_left_alone);
    return s;
}

GST_CHECK_MAIN(hard_scenes);
