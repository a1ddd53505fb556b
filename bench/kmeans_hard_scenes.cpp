// method=kmeans' estimator alone on the hard scenes of issue 12
// (tests/core/hard_scene_frames.hpp) at 640x480, estimated at the
// element's analysis size (320x240, area-averaged): the figures of
// docs/methods.md, "Weak texture and extreme shake".
//
//   build/bench/kmeans-hard-scenes weak|extreme|large|pan [contrast] [noise-grey]
//
// Prints the RMS translation error against the poses (full-resolution px;
// a pair without an estimate counts as motion 0), the pairs estimated, the
// error over those, the mean confidence and samples, and with a shutter the
// error against the motion of the exposure's mean pose (what the blurred
// picture shows).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <opencv2/imgproc.hpp>

#include "estimators/kmeans_flow_estimator.hpp"
#include "hard_scene_frames.hpp"

using namespace disstab;
using namespace disstab::test;

int main(int argc, char** argv) {
    const std::string scene = argc > 1 ? argv[1] : "weak";
    HardScene s = scene == "extreme" ? extreme_shake_with_blur()
                  : scene == "large" ? large_object_on_plain()
                  : scene == "pan"   ? sudden_fast_pan()
                                     : weak_texture();
    if (argc > 2) s.contrast = std::atof(argv[2]);
    if (argc > 3) s.noise_grey = std::atof(argv[3]);
    cv::setNumThreads(1);
    std::vector<RigidTransform> poses;
    const std::vector<cv::Mat> frames = render_hard_scene(s, cv::Size(640, 480), poses);
    KMeansFlowEstimator est{KMeansFlowOptions{}};
    cv::Mat prev, curr;
    double all2 = 0, ok2 = 0, blur2 = 0, conf = 0, samples = 0;
    int pairs = 0, ok = 0, blurred = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        cv::resize(frames[i], curr, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
        if (i > 0) {
            const MotionEstimate r = est.estimate(prev, curr);
            const RigidTransform t = synth::motion_between(poses[i - 1], poses[i]);
            const double ex = 2 * r.motion.dx_px - t.dx_px, ey = 2 * r.motion.dy_px - t.dy_px;
            all2 += ex * ex + ey * ey;
            if (r.ok) ok2 += ex * ex + ey * ey;
            ok += r.ok;
            conf += r.confidence;
            samples += r.support;
            ++pairs;
            if (s.shutter > 0 && i > 1) {
                // hard_scene_frames averages the poses back along the last
                // step, over `shutter` of it: the picture is shutter/2 of a
                // step behind the pose.
                const RigidTransform t0 = synth::motion_between(poses[i - 2], poses[i - 1]);
                const double cx = t.dx_px - 0.5 * s.shutter * (t.dx_px - t0.dx_px);
                const double cy = t.dy_px - 0.5 * s.shutter * (t.dy_px - t0.dy_px);
                blur2 +=
                    std::pow(2 * r.motion.dx_px - cx, 2) + std::pow(2 * r.motion.dy_px - cy, 2);
                ++blurred;
            }
        }
        cv::swap(prev, curr);
    }
    std::printf(
        "%s contrast %.2f noise %.1f: %.3f px RMS, %d/%d pairs estimated (%.3f px on those), mean "
        "confidence %.2f, mean support %.0f\n",
        scene.c_str(), s.contrast, s.noise_grey, std::sqrt(all2 / pairs), ok, pairs,
        std::sqrt(ok2 / std::max(1, ok)), conf / pairs, samples / pairs);
    if (blurred)
        std::printf("  against the exposure's mean pose: %.3f px RMS\n",
                    std::sqrt(blur2 / blurred));
}
