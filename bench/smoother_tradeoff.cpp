// Jitter, follow error, crop and acceleration of every planner (smoother) at
// every look-ahead, on the TRUE camera path of every disstab-shake profile:
// no estimation error is involved, so this is the limit any estimator plus
// that planner can reach. Reference rows: centred, one-sided (causal) and
// whole-clip Gaussian windows, and vid.stab's default smoothing emulated on
// the same path. docs/smoothing.md ("Measured trade-off") is written from it.
//
//   build/bench/smoother-tradeoff [--frames N] [--size WxH] [--fps F] [--seed N]
//                                 [--profiles a,b] [--csv FILE] [--summary-only]
//                                 [--crop-budget B] [--planner KEY=V,...] [--only TEXT]
//                                 [--time-frames N]
//
// --crop-budget: the budget every smoother is held to (default: the
// element's, recommended_config()); 0 measures the smoothers unbounded.
// --planner: PlannerOptions fields for smoother=planner (planner_option()),
// for tuning runs. --only: only the settings whose name contains TEXT (and
// the references they are compared with). --time-frames: instead of the
// tables, the CPU time per frame of each smoother setting on an N-frame
// strong-shake path (many budget bounds active), for docs/performance.md.
//
// The defaults are those of bench/clips.sh (150 frames, 640x480, 30 fps,
// seed 1), so that a profile's path here is the truth CSV of bench/compare's
// clip, and the measures are disstab-metrics' (src/metrics/plan_score.hpp):
// its true jitter here is what bench/compare would measure with a perfect
// estimator. Deterministic: the same arguments print the same bytes.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "disstab/factory.hpp"
#include "disstab/recommended_config.hpp"
#include "gaussian_path.hpp"  // bench/reference/
#include "metrics/plan_score.hpp"
#include "plan/constrained_planner.hpp"
#include "synthetic/shake_presets.hpp"

using namespace disstab;

namespace {

// Names of the SmootherKind values (the element's enum nicks). A kind
// missing here still gets its rows, as "smoother-<value>".
std::string kind_name(SmootherKind k) {
    switch (k) {
        case SmootherKind::Kalman:
            return "kalman";
        case SmootherKind::None:
            return "none";
        case SmootherKind::MovingAverage:
            return "moving-average";
        case SmootherKind::Planner:
            return "planner";
    }
    return "smoother-" + std::to_string(int(k));
}

// Every SmootherKind the factory builds (config.hpp's enum, whatever it holds
// at build time): values 0..63 that make_smoother() accepts.
std::vector<SmootherKind> all_kinds() {
    std::vector<SmootherKind> kinds;
    for (int v = 0; v < 64; ++v) {
        StabilizerConfig c;
        c.smoother = SmootherKind(v);
        try {
            if (make_smoother(c)) kinds.push_back(c.smoother);
        } catch (const std::exception&) {}
    }
    return kinds;
}

struct Clip {
    std::string profile;
    std::vector<RigidTransform> raw;  // accumulated true inter-frame motion (a perfect estimator)
    std::vector<metrics::TruthRow> truth;
};

Clip make_clip(const synth::ShakePreset& preset, int frames, cv::Size size, double fps,
               std::uint64_t seed) {
    const synth::ShakeProfile profile = synth::preset_profile(preset, size.width, fps, seed);
    const auto poses = synth::camera_path(profile, frames);
    const auto intended = synth::intended_path(profile, frames);
    Clip clip;
    clip.profile = preset.name;
    RigidTransform raw;
    for (int t = 0; t < frames; ++t) {
        if (t > 0) raw = compose(synth::motion_between(poses[t - 1], poses[t]), raw);
        clip.raw.push_back(raw);
        metrics::TruthRow row;
        row.frame = t;
        row.pose = {poses[t].dx_px, poses[t].dy_px, poses[t].angle_rad};
        row.intended = {intended[t].dx_px, intended[t].dy_px, intended[t].angle_rad};
        clip.truth.push_back(row);
    }
    return clip;
}

// The smoother's path for every frame, as the stabilizer would get it: in
// the crop budget of `size` (config.border.crop_budget); smoother=planner
// over the whole clip is the two-pass plan (transform-input-mode=resmooth).
std::vector<RigidTransform> run_smoother(const StabilizerConfig& config,
                                         const std::vector<RigidTransform>& raw, cv::Size size) {
    if (config.smoother == SmootherKind::Planner && config.lookahead_frames >= int(raw.size()))
        return plan_recorded_path(raw, config.planner, config.border.crop_budget, size);
    auto smoother = make_smoother(config);
    std::vector<RigidTransform> out;
    for (const auto& p : raw) {
        smoother->set_frame_size(size);
        smoother->push(p);
        while (auto s = smoother->pop_smoothed()) out.push_back(*s);
    }
    smoother->drain();
    while (auto s = smoother->pop_smoothed()) out.push_back(*s);
    return out;
}

struct Setting {
    std::string name;        // planner and its parameters
    std::string family;      // for the plot: one line per family
    std::string latency;     // frames held back, or "clip" (needs the whole clip)
    int latency_frames = 0;  // for sorting/plotting; the clip length for "clip"
    bool reference = false;
    // Exactly one of these.
    std::optional<StabilizerConfig> config;
    double sigma = 0;
    int back = 0, ahead = 0;
    bench::WindowEdge edge = bench::WindowEdge::Symmetric;
};

std::vector<RigidTransform> plan(const Setting& s, const std::vector<RigidTransform>& raw,
                                 cv::Size size) {
    if (s.config) return run_smoother(*s.config, raw, size);
    return bench::gaussian_path(raw, s.sigma, s.back, s.ahead, s.edge);
}

std::vector<Setting> settings(int frames, const std::vector<int>& lookaheads, double crop_budget,
                              const PlannerOptions& planner) {
    std::vector<Setting> out;
    for (SmootherKind kind : all_kinds()) {
        std::vector<int> seen;
        for (int l : lookaheads) {
            StabilizerConfig c;
            c.smoother = kind;
            c.border.crop_budget = crop_budget;
            c.planner = planner;
            c.lookahead_frames = l < 0 ? frames : l;
            const int latency = make_smoother(c)->lookahead_frames();
            bool dup = false;
            for (int v : seen) dup = dup || v == latency;
            if (dup) continue;  // none ignores the look-ahead; moving-average holds max(1, L)
            seen.push_back(latency);
            Setting s;
            s.family = kind_name(kind);
            s.name =
                kind == SmootherKind::None
                    ? s.family
                    : s.family + (l < 0 ? " lookahead=clip" : " lookahead=" + std::to_string(l));
            s.latency = l < 0 ? "clip" : std::to_string(latency);
            s.latency_frames = latency;
            s.config = c;
            out.push_back(s);
        }
    }
    // The README's steadiest look-ahead recipe (q = 0.001).
    for (int l : lookaheads) {
        if (l == 0) continue;
        Setting s;
        StabilizerConfig c;
        c.smoother = SmootherKind::Kalman;
        c.border.crop_budget = crop_budget;
        c.kalman.process_noise = 0.001;
        c.lookahead_frames = l < 0 ? frames : l;
        s.family = "kalman q=0.001";
        s.name = s.family + (l < 0 ? " lookahead=clip" : " lookahead=" + std::to_string(l));
        s.latency = l < 0 ? "clip" : std::to_string(l);
        s.latency_frames = l < 0 ? frames : l;
        s.config = c;
        out.push_back(s);
    }
    auto ref = [&](const std::string& family, const std::string& name, double sigma, int back,
                   int ahead, bench::WindowEdge edge, const std::string& latency,
                   int latency_frames) {
        Setting s;
        s.family = family;
        s.name = name;
        s.reference = true;
        s.sigma = sigma;
        s.back = back;
        s.ahead = ahead;
        s.edge = edge;
        s.latency = latency;
        s.latency_frames = latency_frames;
        out.push_back(s);
    };
    for (double sigma : {5.0, 15.0})
        ref("gaussian causal sigma=" + cv::format("%g", sigma),
            "gaussian causal sigma=" + cv::format("%g", sigma) + " (past " +
                std::to_string(int(3 * sigma)) + ")",
            sigma, int(3 * sigma), 0, bench::WindowEdge::Renormalise, "0", 0);
    for (int l : lookaheads)
        if (l > 0)
            ref("gaussian centred",
                "gaussian centred sigma=" + std::to_string(l) + " +-" + std::to_string(l), l, l, l,
                bench::WindowEdge::Symmetric, std::to_string(l), l);
    ref("gaussian whole clip", "gaussian whole clip sigma=30", 30.0, frames, frames,
        bench::WindowEdge::Symmetric, "clip", frames);
    ref("vid.stab", "vid.stab smoothing=15 (emulated)", bench::vidstab_sigma(15), 15, 15,
        bench::WindowEdge::Renormalise, "clip", frames);
    return out;
}

struct Result {
    const Setting* setting;
    const Clip* clip;
    metrics::PlanScore score;
};

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, sep))
        if (!item.empty()) out.push_back(item);
    return out;
}

[[noreturn]] void usage(int rc) {
    std::fprintf(rc ? stderr : stdout,
                 "usage: smoother-tradeoff [--frames N] [--size WxH] [--fps F] [--seed N]\n"
                 "                         [--profiles a,b,...] [--csv FILE] [--summary-only]\n"
                 "                         [--crop-budget B] [--planner KEY=V,...] [--only TEXT]\n"
                 "                         [--time-frames N]\n"
                 "defaults: bench/clips.sh's clips (150 frames, 640x480, 30 fps, seed 1), every\n"
                 "disstab-shake profile; markdown on stdout, one CSV row per profile and setting\n"
                 "with --csv.\n");
    std::exit(rc);
}

// One PlannerOptions field by name (the field's own name), for --planner.
bool planner_option(PlannerOptions& o, const std::string& key, double v) {
    if (key == "follow_weight")
        o.follow_weight = v;
    else if (key == "velocity_weight")
        o.velocity_weight = v;
    else if (key == "acceleration_weight")
        o.acceleration_weight = v;
    else if (key == "jerk_weight")
        o.jerk_weight = v;
    else if (key == "angle_share")
        o.angle_share = v;
    else if (key == "acceleration_huber_px")
        o.acceleration_huber_px = v;
    else if (key == "huber_iterations")
        o.huber_iterations = int(v);
    else if (key == "past_frames")
        o.past_frames = int(v);
    else if (key == "causal_sigma_frames")
        o.causal_sigma_frames = v;
    else if (key == "plan_budget_slack")
        o.plan_budget_slack = v;
    else if (key == "causal_trend_share")
        o.causal_trend_share = v;
    else if (key == "fast_move_factor")
        o.fast_move_factor = v;
    else if (key == "fast_move_jump_frames")
        o.fast_move_jump_frames = int(v);
    else if (key == "fast_move_ramp_share")
        o.fast_move_ramp_share = v;
    else if (key == "fast_move_budget_share")
        o.fast_move_budget_share = v;
    else if (key == "fast_move_follow_scale")
        o.fast_move_follow_scale = v;
    else if (key == "causal_lag_margin_share")
        o.causal_lag_margin_share = v;
    else if (key == "causal_fast_move_ramps")
        o.causal_fast_move_ramps = v != 0;
    else if (key == "causal_offset_fade_frames")
        o.causal_offset_fade_frames = v;
    else if (key == "recorded_horizon_frames")
        o.recorded_horizon_frames = int(v);
    else
        return false;
    return true;
}

std::string f2(double v) {
    return cv::format("%.2f", v);
}
std::string f3(double v) {
    return cv::format("%.3f", v);
}

}  // namespace

int main(int argc, char** argv) {
    int frames = 150;
    cv::Size size(640, 480);
    double fps = 30.0;
    std::uint64_t seed = 1;
    std::string csv_path;
    bool summary_only = false;
    std::vector<std::string> profiles;
    const StabilizerConfig recommended = recommended_config();
    double crop_budget = recommended.border.crop_budget;
    PlannerOptions planner = recommended.planner;
    std::string only;
    int time_frames = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) usage(2);
            return argv[++i];
        };
        if (a == "--frames")
            frames = std::atoi(value().c_str());
        else if (a == "--size") {
            const std::string v = value();
            if (std::sscanf(v.c_str(), "%dx%d", &size.width, &size.height) != 2) usage(2);
        } else if (a == "--fps")
            fps = std::atof(value().c_str());
        else if (a == "--seed")
            seed = std::strtoull(value().c_str(), nullptr, 10);
        else if (a == "--profiles")
            profiles = split(value(), ',');
        else if (a == "--csv")
            csv_path = value();
        else if (a == "--summary-only")
            summary_only = true;
        else if (a == "--crop-budget")
            crop_budget = std::atof(value().c_str());
        else if (a == "--only")
            only = value();
        else if (a == "--time-frames")
            time_frames = std::atoi(value().c_str());
        else if (a == "--planner") {
            for (const std::string& kv : split(value(), ',')) {
                const std::size_t eq = kv.find('=');
                if (eq == std::string::npos ||
                    !planner_option(planner, kv.substr(0, eq), std::atof(kv.c_str() + eq + 1))) {
                    std::fprintf(stderr, "smoother-tradeoff: bad --planner item '%s'\n",
                                 kv.c_str());
                    return 2;
                }
            }
        } else if (a == "-h" || a == "--help")
            usage(0);
        else
            usage(2);
    }
    if (frames < 40 || size.width < 64 || size.height < 48 || fps <= 0) usage(2);
    if (profiles.empty())
        for (const auto& p : synth::shake_presets()) profiles.push_back(p.name);

    if (time_frames > 0) {
        // CPU time of the smoothers alone (std::clock: this process's time).
        const Clip clip =
            make_clip(*synth::find_shake_preset("strong-shake"), time_frames, size, fps, seed);
        std::printf(
            "| smoother | latency (frames) | ms per frame (%d frames, strong-shake, crop budget "
            "%g) |\n|---|---|---:|\n",
            time_frames, crop_budget);
        for (const auto& s : settings(time_frames, {0, 5, 10, 15, 30, -1}, crop_budget, planner)) {
            if (!s.config || (!only.empty() && s.name.find(only) == std::string::npos)) continue;
            const std::clock_t start = std::clock();
            const auto path = run_smoother(*s.config, clip.raw, size);
            const double ms = 1e3 * double(std::clock() - start) / CLOCKS_PER_SEC;
            std::printf("| %s | %s | %.4f |\n", s.name.c_str(), s.latency.c_str(),
                        ms / std::max<std::size_t>(1, path.size()));
        }
        return 0;
    }

    std::vector<Clip> clips;
    for (const auto& name : profiles) {
        const synth::ShakePreset* p = synth::find_shake_preset(name);
        if (!p) {
            std::fprintf(stderr, "smoother-tradeoff: unknown profile '%s'\n", name.c_str());
            return 2;
        }
        clips.push_back(make_clip(*p, frames, size, fps, seed));
    }
    const std::vector<int> lookaheads = {0, 5, 10, 15, 30, -1};  // -1: the whole clip
    std::vector<Setting> all = settings(frames, lookaheads, crop_budget, planner);
    if (!only.empty()) {
        // Keep the matching settings and every reference (the Gaussians they are compared with).
        std::vector<Setting> kept;
        for (const auto& s : all)
            if (s.reference || s.name.find(only) != std::string::npos) kept.push_back(s);
        all = kept;
    }

    std::vector<Result> results;
    for (const auto& s : all)
        for (const auto& clip : clips) {
            const std::vector<RigidTransform> path = plan(s, clip.raw, size);
            std::vector<metrics::Pose> corrections;
            for (std::size_t t = 0; t < path.size() && t < clip.raw.size(); ++t) {
                const RigidTransform c = compose(path[t], inverse(clip.raw[t]));
                corrections.push_back({c.dx_px, c.dy_px, c.angle_rad});
            }
            const auto score = metrics::score_plan(clip.truth, corrections, size);
            if (!score) {
                std::fprintf(stderr, "smoother-tradeoff: %s on %s: no score (%zu of %d frames)\n",
                             s.name.c_str(), clip.profile.c_str(), path.size(), frames);
                return 1;
            }
            results.push_back({&s, &clip, *score});
        }
    auto find = [&](const std::string& name, const std::string& profile) -> const Result* {
        for (const auto& r : results)
            if (r.setting->name == name && r.clip->profile == profile) return &r;
        return nullptr;
    };
    // The centred Gaussian with the same look-ahead (whole clip: the
    // whole-clip Gaussian): the "against the limit" reference of issue 11.
    auto gaussian_for = [&](const Setting& s) -> std::string {
        if (s.latency == "clip") return "gaussian whole clip sigma=30";
        if (s.latency_frames == 0) return "gaussian causal sigma=15 (past 45)";
        for (const auto& g : all)
            if (g.family == "gaussian centred" && g.latency_frames == s.latency_frames)
                return g.name;
        return {};
    };

    std::printf(
        "True camera path of each disstab-shake profile (%d frames %dx%d @ %g fps, seed %llu: "
        "bench/clips.sh's clips), no estimation error. True jitter and follow error as "
        "disstab-metrics computes them (corner high-pass / low-pass of D_t, +-15 frames); "
        "crop: the share of the frame (linear) a fixed crop keeps so that no frame shows a "
        "border, rotation at the corners included; acceleration: RMS over frames of the "
        "second difference of what the output shows (frame corners), over the input's. Every "
        "smoother is held to a crop budget of %g (%s; the Gaussian references are not).\n\n",
        frames, size.width, size.height, fps, static_cast<unsigned long long>(seed), crop_budget,
        crop_budget == recommended.border.crop_budget ? "the element's default" : "--crop-budget");

    // Summary: one row per setting.
    std::printf("| planner | latency (frames) |");
    for (const auto& c : clips) std::printf(" %s: true jitter px |", c.profile.c_str());
    std::printf(
        " mean follow px | worst crop | worst accel out/in | jitter / the Gaussian's (worst "
        "profile) | "
        "as steady as the Gaussian at no larger crop (profiles) |\n|---|---|");
    for (std::size_t i = 0; i < clips.size(); ++i) std::printf("---:|");
    std::printf("---:|---:|---:|---:|---:|\n");
    for (const auto& s : all) {
        std::printf("| %s | %s |", s.name.c_str(), s.latency.c_str());
        double follow = 0, crop = 1, accel = 0, worst_ratio = 0;
        int at_limit = 0;
        const std::string g = gaussian_for(s);
        for (const auto& c : clips) {
            const Result* r = find(s.name, c.profile);
            std::printf(" %s |", f2(r->score.true_jitter_px).c_str());
            follow += r->score.follow_error_px / clips.size();
            crop = std::min(crop, r->score.crop);
            accel = std::max(accel, r->score.accel_rms_px / r->score.input_accel_rms_px);
            if (const Result* gr = g.empty() || g == s.name ? nullptr : find(g, c.profile)) {
                worst_ratio =
                    std::max(worst_ratio, r->score.true_jitter_px / gr->score.true_jitter_px);
                // Crop within 0.001 counts as equal (printed to 3 decimals).
                at_limit += r->score.true_jitter_px <= gr->score.true_jitter_px &&
                            r->score.crop >= gr->score.crop - 1e-3;
            }
        }
        const std::string limit =
            worst_ratio > 0 ? std::to_string(at_limit) + "/" + std::to_string(clips.size()) : "–";
        std::printf(" %s | %s | %s | %s | %s |\n", f2(follow).c_str(), f3(crop).c_str(),
                    f2(accel).c_str(), worst_ratio > 0 ? f2(worst_ratio).c_str() : "–",
                    limit.c_str());
    }

    if (!summary_only)
        for (const auto& c : clips) {
            std::printf(
                "\n### %s\n\n| planner | latency (frames) | true jitter px | follow px | "
                "follow peak px | crop (fixed) | crop (mean) | accel RMS px | accel out/in | "
                "accel peak out/in |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
                c.profile.c_str());
            for (const auto& s : all) {
                const metrics::PlanScore& sc = find(s.name, c.profile)->score;
                std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", s.name.c_str(),
                            s.latency.c_str(), f2(sc.true_jitter_px).c_str(),
                            f2(sc.follow_error_px).c_str(), f2(sc.follow_peak_px).c_str(),
                            f3(sc.crop).c_str(), f3(sc.crop_mean).c_str(),
                            f2(sc.accel_rms_px).c_str(),
                            f2(sc.accel_rms_px / sc.input_accel_rms_px).c_str(),
                            f2(sc.accel_peak_px / sc.input_accel_peak_px).c_str());
            }
        }

    if (!csv_path.empty()) {
        std::ofstream csv(csv_path);
        csv << "profile,planner,family,reference,latency,latency_frames,true_jitter_px,"
               "follow_error_px,follow_peak_px,crop,crop_mean,accel_rms_px,input_accel_rms_px,"
               "accel_peak_px,input_accel_peak_px\n";
        for (const auto& r : results) {
            const auto& sc = r.score;
            csv << r.clip->profile << ',' << r.setting->name << ',' << r.setting->family << ','
                << (r.setting->reference ? 1 : 0) << ',' << r.setting->latency << ','
                << r.setting->latency_frames << ','
                << cv::format("%.4f,%.4f,%.4f,%.5f,%.5f,%.4f,%.4f,%.4f,%.4f", sc.true_jitter_px,
                              sc.follow_error_px, sc.follow_peak_px, sc.crop, sc.crop_mean,
                              sc.accel_rms_px, sc.input_accel_rms_px, sc.accel_peak_px,
                              sc.input_accel_peak_px)
                << '\n';
        }
        if (!csv) {
            std::fprintf(stderr, "smoother-tradeoff: cannot write '%s'\n", csv_path.c_str());
            return 1;
        }
    }
    return 0;
}
