// Per-frame cost of method=kmeans in the core (no GStreamer): analysis
// (scale, Farneback, clustering, fit), smoothing and the warp of an I420
// frame, on one thread, on synthetic shaky footage with a moving object.
//
//   build/bench/bench-kmeans [frames]
//   build/bench/bench-kmeans --accuracy WxH [frames]
// --accuracy: errors of method=kmeans (both flows) against the generator's
// truth on method_accuracy's five sequences scaled to WxH, analysed at the
// capped working resolution (analysis_max_px 480) and without the cap
// (analysis-scale alone), in full-resolution pixels (docs/performance.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "accuracy_sequences.hpp"
#include "disstab/stabilizer.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;
using Clock = std::chrono::steady_clock;

namespace {

int accuracy(cv::Size size, int frames) {
    const auto& sequences = bench::accuracy_sequences();
    std::printf(
        "%dx%d, %d frames, smoother=none, one thread; mean / max error, full-resolution px and "
        "deg\n\n",
        size.width, size.height, frames);
    std::printf(
        "| sequence | flow | analysis_max_px 0 (analysis-scale only) | analysis_max_px 480 "
        "|\n|---|---|---|---|\n");
    for (const bench::Sequence& seq : sequences) {
        const bench::RenderedSequence rendered = bench::render_sequence(seq, size, frames);
        const auto& poses = rendered.poses;
        const auto& images = rendered.images;
        for (DenseFlowKind flow : {DenseFlowKind::Farneback, DenseFlowKind::DIS}) {
            std::printf("| %s | %s |", seq.name, flow == DenseFlowKind::DIS ? "dis" : "farneback");
            for (int cap : {0, 480}) {
                StabilizerConfig config;
                config.kmeans.flow = flow;
                config.analysis_max_px = cap;
                config.smoother = SmootherKind::None;
                config.threads = 1;
                Stabilizer stab(config);
                double sum_t = 0, max_t = 0, sum_r = 0, max_r = 0;
                for (int i = 0; i < frames; ++i) {
                    stab.push(images[i], LumaSource::Grey);
                    const FrameResult r = *stab.pop();
                    if (i == 0) continue;
                    const RigidTransform truth = synth::motion_between(poses[i - 1], poses[i]);
                    const RigidTransform& e = r.estimate.motion;
                    const double t = std::hypot(e.dx_px - truth.dx_px, e.dy_px - truth.dy_px);
                    const double a = std::fabs(deg_from_rad(e.angle_rad - truth.angle_rad));
                    sum_t += t;
                    max_t = std::max(max_t, t);
                    sum_r += a;
                    max_r = std::max(max_r, a);
                }
                std::printf(" %.3f / %.3f px, %.4f / %.4f deg |", sum_t / (frames - 1), max_t,
                            sum_r / (frames - 1), max_r);
            }
            std::printf("\n");
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc > 2 && !std::strcmp(argv[1], "--accuracy")) {
        cv::setNumThreads(1);
        int w = 1920, h = 1080;
        std::sscanf(argv[2], "%dx%d", &w, &h);
        return accuracy({w, h}, argc > 3 ? std::atoi(argv[3]) : 60);
    }
    const int frames = argc > 1 ? std::atoi(argv[1]) : 120;
    cv::setNumThreads(1);
    std::printf("| resolution | analysis | estimate+smooth ms | warp I420 ms | total ms | fps |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (cv::Size size : {cv::Size(640, 480), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
        synth::SyntheticScene scene(size, 3);
        scene.add_object(
            {cv::Rect2d(size.width * 0.1, size.height * 0.2, size.width * 0.2, size.height * 0.25),
             cv::Point2d(size.width / 160.0, 0.5), 5});
        synth::ShakeProfile profile;
        profile.jitter_px = 4.0 * size.width / 640.0;
        profile.pan_px_per_frame = {0.5, 0.2};
        const auto poses = synth::camera_path(profile, frames);
        // Render first: the generator is not what is measured.
        std::vector<cv::Mat> luma(frames);
        for (int i = 0; i < frames; ++i) luma[i] = scene.render(poses[i], i);
        const cv::Size chroma_size(size.width / 2, size.height / 2);
        cv::Mat u(chroma_size, CV_8UC1, cv::Scalar(128)), v = u.clone();
        cv::Mat out_y(size, CV_8UC1), out_u(chroma_size, CV_8UC1), out_v(chroma_size, CV_8UC1);

        StabilizerConfig config;
        config.threads = 1;
        Stabilizer stab(config);
        double t_est = 0, t_warp = 0;
        for (int i = 0; i < frames; ++i) {
            const auto t0 = Clock::now();
            stab.push(luma[i], LumaSource::Grey);
            const FrameResult r = *stab.pop();
            const auto t1 = Clock::now();
            const Compensator& comp = stab.compensator();
            comp.warp_plane(luma[i], out_y, r.correction, size, {1, 1}, cv::Scalar(16));
            comp.warp_plane(u, out_u, r.correction, size, {2, 2}, cv::Scalar(128));
            comp.warp_plane(v, out_v, r.correction, size, {2, 2}, cv::Scalar(128));
            const auto t2 = Clock::now();
            t_est += std::chrono::duration<double, std::milli>(t1 - t0).count();
            t_warp += std::chrono::duration<double, std::milli>(t2 - t1).count();
        }
        const double total = (t_est + t_warp) / frames;
        double s = config.analysis_scale;
        if (config.analysis_max_px > 0)
            s = std::min(s, double(config.analysis_max_px) / std::max(size.width, size.height));
        std::printf("| %dx%d | %dx%d | %.2f | %.2f | %.2f | %.1f |\n", size.width, size.height,
                    int(std::lround(size.width * s)), int(std::lround(size.height * s)),
                    t_est / frames, t_warp / frames, total, 1000.0 / total);
    }
    return 0;
}
