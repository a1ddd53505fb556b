// The accuracy table of docs/methods.md (after the course deck's pages
// 71-72): every method on synthetic sequences with known shake, errors
// against ground truth per frame, and time per frame.
//
//   build/bench/method-accuracy [frames] [csv-dir|-] [only]
// prints the markdown table; with csv-dir, writes one CSV of per-frame
// errors per sequence for bench/plot_accuracy.py; with only, runs the
// methods whose name contains it.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "accuracy_sequences.hpp"
#include "disstab/stabilizer.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;

namespace {

struct Method {
    const char* name;
    MethodKind kind;
    DenseFlowKind flow = DenseFlowKind::Farneback;
};

struct FrameError {
    double translation_px, rotation_deg, vector_angle_deg;
};

// Angle between the estimated and the true translation vector, degrees;
// undefined (skipped) when the true vector is shorter than half a pixel.
double vector_angle_deg(const RigidTransform& e, const RigidTransform& t) {
    const double nt = std::hypot(t.dx_px, t.dy_px), ne = std::hypot(e.dx_px, e.dy_px);
    if (nt < 0.5 || ne < 1e-9) return -1;
    const double c = (e.dx_px * t.dx_px + e.dy_px * t.dy_px) / (nt * ne);
    return deg_from_rad(std::acos(std::clamp(c, -1.0, 1.0)));
}

}  // namespace

int main(int argc, char** argv) {
    const int frames = argc > 1 ? std::atoi(argv[1]) : 60;
    std::string csv_dir = argc > 2 ? argv[2] : "";
    if (csv_dir == "-") csv_dir.clear();
    const std::string only = argc > 3 ? argv[3] : "";
    cv::setNumThreads(1);
    const Method all_methods[] = {
        {"kmeans", MethodKind::KMeans},
        {"kmeans (flow=dis)", MethodKind::KMeans, DenseFlowKind::DIS},
        {"kmeans (flow=dis-fine)", MethodKind::KMeans, DenseFlowKind::DISFine},
        {"kmeans (flow=dis-sparse)", MethodKind::KMeans, DenseFlowKind::DISSparse},
        {"block", MethodKind::Block},
        {"phase", MethodKind::Phase},
        {"harris", MethodKind::Harris},
        {"anisotropy", MethodKind::Anisotropy}};
    std::vector<Method> methods;
    for (const Method& m : all_methods)
        if (only.empty() || std::string(m.name).find(only) != std::string::npos)
            methods.push_back(m);
    const auto& sequences = bench::accuracy_sequences();
    const cv::Size size(640, 480);
    std::printf(
        "640x480, analysis-scale 0.5, %d frames per sequence, one thread; errors at full "
        "resolution.\n\n",
        frames);
    std::printf(
        "| sequence | method | mean err px | max err px | mean err deg | max err deg | mean vector "
        "angle err deg | ms/frame |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (const bench::Sequence& seq : sequences) {
        const bench::RenderedSequence rendered = bench::render_sequence(seq, size, frames);
        const auto& poses = rendered.poses;
        const auto& images = rendered.images;
        std::vector<std::vector<FrameError>> per_method;
        for (const Method& m : methods) {
            StabilizerConfig config;
            config.method = m.kind;
            config.kmeans.flow = m.flow;
            config.smoother = SmootherKind::None;
            Stabilizer stab(config);
            std::vector<FrameError> errors;
            double ms = 0, sum_t = 0, max_t = 0, sum_r = 0, max_r = 0, sum_v = 0;
            int nv = 0;
            for (int i = 0; i < frames; ++i) {
                const auto t0 = std::chrono::steady_clock::now();
                stab.push(images[i], LumaSource::Grey);
                const FrameResult r = *stab.pop();
                ms +=
                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count();
                if (i == 0) continue;
                const RigidTransform truth = synth::motion_between(poses[i - 1], poses[i]);
                const RigidTransform& e = r.estimate.motion;
                FrameError fe{std::hypot(e.dx_px - truth.dx_px, e.dy_px - truth.dy_px),
                              std::fabs(deg_from_rad(e.angle_rad - truth.angle_rad)),
                              vector_angle_deg(e, truth)};
                errors.push_back(fe);
                sum_t += fe.translation_px;
                max_t = std::max(max_t, fe.translation_px);
                sum_r += fe.rotation_deg;
                max_r = std::max(max_r, fe.rotation_deg);
                if (fe.vector_angle_deg >= 0) {
                    sum_v += fe.vector_angle_deg;
                    ++nv;
                }
            }
            const int n = frames - 1;
            std::printf("| %s | %s | %.3f | %.3f | %.4f | %.4f | %s | %.2f |\n", seq.name, m.name,
                        sum_t / n, max_t, sum_r / n, max_r,
                        nv ? cv::format("%.3f", sum_v / nv).c_str() : "-", ms / frames);
            per_method.push_back(errors);
        }
        if (!csv_dir.empty()) {
            std::ofstream csv(csv_dir + "/accuracy-" + seq.slug + ".csv");
            csv << "frame";
            for (const Method& m : methods)
                csv << "," << m.name << "_px," << m.name << "_deg," << m.name << "_vector_deg";
            csv << "\n";
            for (int i = 0; i + 1 < frames; ++i) {
                csv << i + 1;
                for (const auto& errors : per_method)
                    csv << "," << errors[i].translation_px << "," << errors[i].rotation_deg << ","
                        << errors[i].vector_angle_deg;
                csv << "\n";
            }
        }
    }
    return 0;
}
