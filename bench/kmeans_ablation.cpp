// What the largest-cluster rule of method=kmeans buys: per-frame motion
// error against ground truth for the product's aggregation and for the
// baselines, on synthetic shaky sequences with independently moving objects;
// and the product's rule on the two DIS flows.
//
//   build/bench/kmeans-ablation [frames] [only]   (only: the variants whose name contains it)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "disstab/stabilizer.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;

namespace {

struct Variant {
    const char* name;
    FlowAggregation aggregation;
    GapReference reference;
    bool robust;
    bool by_support;
    DenseFlowKind flow = DenseFlowKind::Farneback;
};

struct Sequence {
    const char* name;
    std::vector<synth::MovingObject> objects;
};

struct Errors {
    double rms_t = 0, max_t = 0, rms_deg = 0, max_deg = 0, k1_share = 0, coverage = 0;
};

Errors run(const Sequence& seq, const Variant& v, int frames) {
    const cv::Size size(640, 480);
    synth::SyntheticScene scene(size, 31);
    for (const auto& o : seq.objects) scene.add_object(o);
    synth::ShakeProfile profile;
    profile.jitter_px = 5.0;
    profile.jitter_deg = 0.8;
    profile.correlation_frames = 1.5;
    profile.pan_px_per_frame = {1.0, 0.3};
    profile.seed = 17;
    const auto poses = synth::camera_path(profile, frames);

    StabilizerConfig config;
    config.smoother = SmootherKind::None;
    config.kmeans.aggregation = v.aggregation;
    config.kmeans.gap_reference = v.reference;
    config.kmeans.robust_fit = v.robust;
    config.kmeans.choose_by_support = v.by_support;
    config.kmeans.flow = v.flow;
    Stabilizer stab(config);
    Errors e;
    int n = 0, k1 = 0;
    for (int i = 0; i < frames; ++i) {
        stab.push(scene.render(poses[i], i), LumaSource::Grey);
        const FrameResult r = *stab.pop();
        e.coverage += scene.object_coverage(i) / frames;
        if (i == 0) continue;
        const RigidTransform truth = synth::motion_between(poses[i - 1], poses[i]);
        const double et = std::hypot(r.estimate.motion.dx_px - truth.dx_px,
                                     r.estimate.motion.dy_px - truth.dy_px);
        const double ea = std::fabs(deg_from_rad(r.estimate.motion.angle_rad - truth.angle_rad));
        e.rms_t += et * et;
        e.rms_deg += ea * ea;
        e.max_t = std::max(e.max_t, et);
        e.max_deg = std::max(e.max_deg, ea);
        if (r.estimate.clusters == 1) ++k1;
        ++n;
    }
    e.rms_t = std::sqrt(e.rms_t / n);
    e.rms_deg = std::sqrt(e.rms_deg / n);
    e.k1_share = double(k1) / n;
    return e;
}

}  // namespace

int main(int argc, char** argv) {
    const int frames = argc > 1 ? std::atoi(argv[1]) : 60;
    const std::string only = argc > 2 ? argv[2] : "";
    const Variant variants[] = {
        {"kmeans: PCA gap, cluster by support, robust fit [product]",
         FlowAggregation::LargestCluster, GapReference::PrincipalAxes, true, true},
        {"kmeans: box gap, largest cluster, LS fit [paper]", FlowAggregation::LargestCluster,
         GapReference::BoundingBox, false, false},
        {"kmeans: box gap, largest cluster, robust fit", FlowAggregation::LargestCluster,
         GapReference::BoundingBox, true, false},
        {"kmeans: PCA gap, largest cluster, robust fit", FlowAggregation::LargestCluster,
         GapReference::PrincipalAxes, true, false},
        {"median of rotation-compensated flow", FlowAggregation::Median,
         GapReference::PrincipalAxes, true, false},
        {"least squares on all vectors", FlowAggregation::LeastSquaresAll,
         GapReference::PrincipalAxes, false, false},
        {"kmeans [product], kmeans-flow=dis", FlowAggregation::LargestCluster,
         GapReference::PrincipalAxes, true, true, DenseFlowKind::DIS},
        {"kmeans [product], kmeans-flow=dis-fine", FlowAggregation::LargestCluster,
         GapReference::PrincipalAxes, true, true, DenseFlowKind::DISFine},
        {"kmeans [product], kmeans-flow=dis-sparse", FlowAggregation::LargestCluster,
         GapReference::PrincipalAxes, true, true, DenseFlowKind::DISSparse},
    };
    const Sequence sequences[] = {
        {"static scene", {}},
        {"one object, 20% of the frame, 9 px/frame",
         {{cv::Rect2d(300, 150, 256, 240), cv::Point2d(-9, 3), 77}}},
        {"two objects, 12% + 10%, opposite directions",
         {{cv::Rect2d(40, 60, 220, 170), cv::Point2d(6, 2), 5},
          {cv::Rect2d(380, 260, 200, 155), cv::Point2d(-5, -3), 6}}},
        {"one object, 35% of the frame, 4 px/frame",
         {{cv::Rect2d(150, 100, 360, 300), cv::Point2d(4, -1), 8}}},
    };
    std::printf(
        "Frames per sequence: %d, 640x480, jitter 5 px / 0.8 deg RMS, pan (1.0, 0.3) px/frame\n\n",
        frames);
    for (const auto& s : sequences) {
        std::printf("### %s\n\n", s.name);
        std::printf(
            "| aggregation | RMS err px | max err px | RMS err deg | max err deg | frames with K=1 "
            "|\n");
        std::printf("|---|---|---|---|---|---|\n");
        for (const auto& v : variants) {
            if (!only.empty() && std::string(v.name).find(only) == std::string::npos) continue;
            const Errors e = run(s, v, frames);
            const bool clustered = v.aggregation == FlowAggregation::LargestCluster;
            std::printf("| %s | %.3f | %.3f | %.4f | %.4f | %s |\n", v.name, e.rms_t, e.max_t,
                        e.rms_deg, e.max_deg,
                        clustered
                            ? (std::to_string(int(std::lround(e.k1_share * 100))) + "%").c_str()
                            : "-");
        }
        std::printf("\n");
    }
    return 0;
}
