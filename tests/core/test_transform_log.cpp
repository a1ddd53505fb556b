// The transform file (docs/transform-format.md): written and read back to
// the bit, normalised so that it applies at another size, found by PTS or
// frame index, malformed files refused; and through the Stabilizer: a file
// written at 640x480 applied at 1280x720 gives the same correction in
// normalised units, in both transform-input modes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "disstab/stabilizer.hpp"
#include "io/transform_log.hpp"
#include "plan/constrained_planner.hpp"
#include "plan/crop_budget.hpp"
#include "synthetic/synthetic_scene.hpp"

using namespace disstab;

namespace {

std::string temp_path(const std::string& name) {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/disstab-test-" + std::to_string(::getpid()) +
           "-" + name;
}

struct TempFile {
    explicit TempFile(const std::string& name) : path(temp_path(name)) {}
    ~TempFile() { std::remove(path.c_str()); }
    std::string path;
};

void write_text(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
}

std::string read_text(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

FrameResult random_result(std::mt19937& rng, std::uint64_t index, cv::Size size) {
    std::uniform_real_distribution<double> px(-40, 40), rad(-0.05, 0.05), u(0, 1);
    auto rigid = [&] { return RigidTransform{px(rng), px(rng), rad(rng)}; };
    FrameResult r;
    r.index = index;
    r.pts_ns = std::int64_t(index) * 33333333;
    r.size = size;
    r.analysed = index % 7 != 0;
    r.estimate.motion = rigid();
    r.estimate.confidence = u(rng);
    r.raw_path = rigid();
    r.smoothed_path = rigid();
    r.correction = rigid();
    r.zoom = 1.0 + 0.1 * u(rng);
    return r;
}

void expect_near(const RigidTransform& a, const RigidTransform& b, double tol,
                 const std::string& what) {
    EXPECT_NEAR(a.dx_px, b.dx_px, tol) << what;
    EXPECT_NEAR(a.dy_px, b.dy_px, tol) << what;
    EXPECT_NEAR(a.angle_rad, b.angle_rad, tol) << what;
}

// A shaky clip of the synthetic scene.
std::vector<cv::Mat> shaky_clip(cv::Size size, int n) {
    synth::SyntheticScene scene(size, 17);
    synth::ShakeProfile profile;
    profile.jitter_px = 5;
    profile.jitter_deg = 0.7;
    profile.pan_px_per_frame = {1.0, 0.4};
    const auto poses = synth::camera_path(profile, n);
    std::vector<cv::Mat> frames;
    for (int i = 0; i < n; ++i) frames.push_back(scene.render(poses[i], i));
    return frames;
}

std::vector<FrameResult> run(const StabilizerConfig& cfg, const std::vector<cv::Mat>& frames,
                             cv::Size resize_to = {}) {
    Stabilizer stab(cfg);
    std::vector<FrameResult> out;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        cv::Mat f = frames[i];
        if (!resize_to.empty()) cv::resize(frames[i], f, resize_to, 0, 0, cv::INTER_LINEAR);
        stab.push(f, LumaSource::Grey, std::int64_t(i) * 33333333);
        while (auto r = stab.pop()) out.push_back(*r);
    }
    stab.drain();
    while (auto r = stab.pop()) out.push_back(*r);
    return out;
}

}  // namespace

TEST(TransformLog, NormalisedUnitsAreFractionsOfTheFrame) {
    const RigidTransform t{64, -24, 0.03};
    const RigidTransform n = normalised(t, {640, 480});
    EXPECT_DOUBLE_EQ(n.dx_px, 0.1);
    EXPECT_DOUBLE_EQ(n.dy_px, -0.05);
    EXPECT_EQ(n.angle_rad, 0.03);
    const RigidTransform big = denormalised(n, {1280, 720});
    EXPECT_DOUBLE_EQ(big.dx_px, 128);
    EXPECT_DOUBLE_EQ(big.dy_px, -36);
    EXPECT_EQ(big.angle_rad, 0.03);
}

TEST(TransformLog, WritesAndReadsBackEveryField) {
    TempFile f("roundtrip.csv");
    const cv::Size size(640, 480);
    std::mt19937 rng(3);
    std::vector<FrameResult> written;
    {
        TransformWriter w(f.path);
        for (int i = 0; i < 50; ++i) {
            written.push_back(random_result(rng, i, size));
            w.write(written.back());
        }
    }
    const TransformLog log = TransformLog::read(f.path);
    EXPECT_EQ(log.size(), size);
    EXPECT_TRUE(log.has_pts());
    ASSERT_EQ(log.records().size(), written.size());
    for (std::size_t i = 0; i < written.size(); ++i) {
        const TransformRecord& r = log.records()[i];
        const FrameResult& w = written[i];
        EXPECT_EQ(r.pts_ns, w.pts_ns);
        EXPECT_EQ(r.frame, w.index);
        EXPECT_EQ(r.analysed, w.analysed);
        EXPECT_EQ(r.confidence, w.estimate.confidence);  // %.17g: to the bit
        EXPECT_EQ(r.zoom, w.zoom);
        // x / w * w and degrees there and back: to rounding
        expect_near(denormalised(r.motion, size), w.estimate.motion, 1e-12, "motion");
        expect_near(denormalised(r.raw, size), w.raw_path, 1e-12, "raw");
        expect_near(denormalised(r.smoothed, size), w.smoothed_path, 1e-12, "smoothed");
        expect_near(denormalised(r.correction, size), w.correction, 1e-12, "correction");
        EXPECT_EQ(r.correction.dx_px, normalised(w.correction, size).dx_px);
    }
}

TEST(TransformLog, TheFileIsTheDocumentedCsv) {
    TempFile f("format.csv");
    FrameResult r;
    r.index = 3;
    r.pts_ns = 100000000;
    r.size = {640, 480};
    r.analysed = true;
    r.estimate.motion = {6.4, -4.8, rad_from_deg(0.5)};
    r.estimate.confidence = 0.75;
    r.correction = {-32, 24, rad_from_deg(-1)};
    r.zoom = 1.25;
    {
        TransformWriter w(f.path);
        w.write(r);
        r.size = {320, 240};  // a new size: a new header line
        r.index = 4;
        w.write(r);
    }
    const std::string text = read_text(f.path);
    EXPECT_EQ(
        text,
        "# disstab transform v1 640x480\n"
        "pts_ns,frame,dx,dy,dtheta_deg,confidence,smoothed_x,smoothed_y,smoothed_theta_deg,"
        "raw_x,raw_y,raw_theta_deg,correction_x,correction_y,correction_theta_deg,zoom,analysed\n"
        "100000000,3,0.01,-0.01,0.5,0.75,0,0,0,0,0,0,-0.050000000000000003,0.050000000000000003,-1,"
        "1.25,1\n"
        "# disstab transform v1 320x240\n"
        "100000000,4,0.02,-0.02,0.5,0.75,0,0,0,0,0,0,-0.10000000000000001,0.10000000000000001,-1,1."
        "25,1\n");
    const TransformLog log = TransformLog::read(f.path);
    EXPECT_EQ(log.size(), cv::Size(640, 480));
    ASSERT_EQ(log.records().size(), 2u);
}

TEST(TransformLog, FindsByTimestampWithinAMillisecondElseByIndex) {
    TempFile f("find.csv");
    write_text(
        f.path,
        "# disstab transform v1 64x48\n"
        "pts_ns,frame,dx,dy,dtheta_deg,confidence,smoothed_x,smoothed_y,smoothed_theta_deg,"
        "raw_x,raw_y,raw_theta_deg,correction_x,correction_y,correction_theta_deg,zoom,analysed\n"
        "0,0,0,0,0,1,0,0,0,0,0,0,0.1,0,0,1,1\n"
        "33333333,1,0,0,0,1,0,0,0,0,0,0,0.2,0,0,1,1\n"
        "66666667,2,0,0,0,1,0,0,0,0,0,0,0.3,0,0,1,1\n");
    const TransformLog log = TransformLog::read(f.path);
    ASSERT_TRUE(log.has_pts());
    // by PTS, whatever the index says
    ASSERT_TRUE(log.find(7, 33333333));
    EXPECT_DOUBLE_EQ(log.find(7, 33333333)->correction.dx_px, 0.2);
    EXPECT_DOUBLE_EQ(log.find(0, 33333333 + 900000)->correction.dx_px, 0.2);
    EXPECT_DOUBLE_EQ(log.find(0, 66666667 - 999999)->correction.dx_px, 0.3);
    EXPECT_EQ(log.find(1, 33333333 + 1100000), nullptr) << "more than 1 ms away";
    EXPECT_EQ(log.find(1, 200000000), nullptr);
    // no PTS on the frame: by index
    EXPECT_DOUBLE_EQ(log.find(2, -1)->correction.dx_px, 0.3);
    EXPECT_EQ(log.find(3, -1), nullptr);

    // a file without timestamps (-1) finds by index only
    TempFile g("find-nopts.csv");
    write_text(
        g.path,
        "# disstab transform v1 64x48\n"
        "pts_ns,frame,dx,dy,dtheta_deg,confidence,smoothed_x,smoothed_y,smoothed_theta_deg,"
        "raw_x,raw_y,raw_theta_deg,correction_x,correction_y,correction_theta_deg,zoom,analysed\n"
        "-1,0,0,0,0,1,0,0,0,0,0,0,0.1,0,0,1,1\n"
        "-1,1,0,0,0,1,0,0,0,0,0,0,0.2,0,0,1,1\n");
    const TransformLog nopts = TransformLog::read(g.path);
    EXPECT_FALSE(nopts.has_pts());
    EXPECT_DOUBLE_EQ(nopts.find(1, 33333333)->correction.dx_px, 0.2);
}

TEST(TransformLog, RefusesWhatIsNotATransformFile) {
    const std::string header =
        "# disstab transform v1 64x48\n"
        "pts_ns,frame,dx,dy,dtheta_deg,confidence,smoothed_x,smoothed_y,smoothed_theta_deg,"
        "raw_x,raw_y,raw_theta_deg,correction_x,correction_y,correction_theta_deg,zoom,analysed\n";
    const std::vector<std::string> bad = {
        "",                                                   // empty
        "hello,world\n",                                      // no magic
        "# disstab transform v1 64x48\n0,0,0\n",              // no column header
        header + "0,0,0,0,0,1,0,0,0,0,0,0,0.1,0,0,1\n",       // 16 columns
        header + "0,0,0,0,0,1,0,0,0,zero,0,0,0.1,0,0,1,1\n",  // not a number
        header + "0,-3,0,0,0,1,0,0,0,0,0,0,0.1,0,0,1,1\n",    // negative frame
    };
    for (std::size_t i = 0; i < bad.size(); ++i) {
        TempFile f("bad" + std::to_string(i) + ".csv");
        write_text(f.path, bad[i]);
        try {
            TransformLog::read(f.path);
            ADD_FAILURE() << "accepted bad file " << i;
        } catch (const TransformFileError& e) {
            EXPECT_FALSE(e.writing());
        }
    }
    try {
        TransformLog::read(temp_path("does-not-exist.csv"));
        ADD_FAILURE() << "read a missing file";
    } catch (const TransformFileError& e) {
        EXPECT_FALSE(e.writing());
    }
    try {
        TransformWriter w("/nonexistent-dir/x.csv");
        ADD_FAILURE() << "created a file in a missing directory";
    } catch (const TransformFileError& e) {
        EXPECT_TRUE(e.writing());
    }
}

// Detect at 640x480, apply at 1280x720: the correction in normalised units
// is the file's, i.e. 2x in x and 1.5x in y in pixels, the angle the same.
TEST(TransformLog, CorrectionModeAppliesTheFileAtAnotherSize) {
    TempFile f("stab.csv");
    const auto frames = shaky_clip({640, 480}, 30);
    StabilizerConfig write_cfg;
    write_cfg.transform_output = f.path;
    const auto original = run(write_cfg, frames);
    ASSERT_EQ(original.size(), frames.size());

    StabilizerConfig read_cfg;
    read_cfg.transform_input = f.path;
    const auto applied = run(read_cfg, frames, {1280, 720});
    ASSERT_EQ(applied.size(), frames.size());
    double largest = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const RigidTransform& o = original[i].correction;
        const RigidTransform& a = applied[i].correction;
        EXPECT_NEAR(a.dx_px, 2.0 * o.dx_px, 1e-9) << i;
        EXPECT_NEAR(a.dy_px, 1.5 * o.dy_px, 1e-9) << i;
        EXPECT_NEAR(a.angle_rad, o.angle_rad, 1e-12) << i;
        EXPECT_EQ(applied[i].zoom, original[i].zoom);
        EXPECT_EQ(applied[i].analysed, original[i].analysed);
        EXPECT_NEAR(applied[i].estimate.motion.dx_px, 2.0 * original[i].estimate.motion.dx_px,
                    1e-9);
        largest = std::max(largest, std::abs(o.dx_px));
    }
    EXPECT_GT(largest, 2.0) << "the clip needs corrections to compare";

    // At the same size the file gives back the same corrections (and so
    // the same pixels) as the run that wrote it.
    const auto same = run(read_cfg, frames);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        expect_near(same[i].correction, original[i].correction, 1e-12, "same size");
        EXPECT_EQ(same[i].zoom, original[i].zoom);
    }
}

// Resmooth: the file's raw path through this stabilizer's smoother. The
// same smoother gives the same corrections back (normalised); another
// smoother gives its own.
TEST(TransformLog, ResmoothModeSmoothsTheFilesRawPath) {
    TempFile f("raw.csv");
    const auto frames = shaky_clip({640, 480}, 40);
    StabilizerConfig write_cfg;
    write_cfg.transform_output = f.path;
    const auto original = run(write_cfg, frames);

    StabilizerConfig read_cfg;
    read_cfg.transform_input = f.path;
    read_cfg.transform_input_mode = TransformInputMode::Resmooth;
    const auto same = run(read_cfg, frames);
    ASSERT_EQ(same.size(), frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
        expect_near(same[i].raw_path, original[i].raw_path, 1e-9, "raw path");
        expect_near(same[i].correction, original[i].correction, 1e-9, "correction");
    }

    // At 1280x720 (the aspect ratio changes, so a rotation only
    // approximately denormalises per axis): within 0.2% of the frame.
    const auto big = run(read_cfg, frames, {1280, 720});
    ASSERT_EQ(big.size(), frames.size());
    double worst = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const RigidTransform a = normalised(big[i].correction, {1280, 720});
        const RigidTransform o = normalised(original[i].correction, {640, 480});
        worst = std::max({worst, std::abs(a.dx_px - o.dx_px), std::abs(a.dy_px - o.dy_px)});
        EXPECT_NEAR(a.angle_rad, o.angle_rad, 1e-9) << i;
    }
    std::printf("resmooth at 1280x720: largest normalised correction difference %.2e\n", worst);
    EXPECT_LT(worst, 0.002);

    // A longer, centred smoother (the second pass of a two-pass run): its
    // own latency and its own, smoother path.
    read_cfg.smoother = SmootherKind::MovingAverage;
    read_cfg.lookahead_frames = 8;
    EXPECT_EQ(Stabilizer(read_cfg).latency_frames(), 8);
    const auto offline = run(read_cfg, frames);
    ASSERT_EQ(offline.size(), frames.size());
    double differs = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        expect_near(offline[i].raw_path, original[i].raw_path, 1e-9, "raw path");
        differs =
            std::max(differs, std::abs(offline[i].correction.dx_px - original[i].correction.dx_px));
    }
    EXPECT_GT(differs, 0.5);
}

// Resmooth with smoother=planner: the whole recorded path is planned at the
// first frame, so there is no latency and every frame pops at once; the
// corrections stay inside the crop budget, and the path is the plan of the
// file's raw path (plan_recorded_path), frame for frame.
TEST(TransformLog, ResmoothWithThePlannerPlansTheWholeFile) {
    TempFile f("plan.csv");
    const auto frames = shaky_clip({640, 480}, 40);
    StabilizerConfig write_cfg;
    write_cfg.transform_output = f.path;
    const auto original = run(write_cfg, frames);

    StabilizerConfig read_cfg;
    read_cfg.transform_input = f.path;
    read_cfg.transform_input_mode = TransformInputMode::Resmooth;
    read_cfg.smoother = SmootherKind::Planner;
    read_cfg.lookahead_frames = 15;  // not needed: the file holds the future
    read_cfg.border.crop_budget = 0.06;
    Stabilizer s(read_cfg);
    EXPECT_EQ(s.latency_frames(), 0);
    std::vector<RigidTransform> raw;
    for (const auto& r : original) raw.push_back(r.raw_path);
    const auto plan = plan_recorded_path(raw, read_cfg.planner, 0.06, {640, 480});
    const CropBudget budget = CropBudget::for_frame(0.06, {640, 480});
    for (std::size_t i = 0; i < frames.size(); ++i) {
        s.push(frames[i], LumaSource::Grey);
        const auto r = s.pop();
        ASSERT_TRUE(r.has_value()) << i;
        EXPECT_TRUE(budget.holds(r->correction)) << i;
        expect_near(r->smoothed_path, plan[i], 1e-6, "planned path");
    }
}

// Frames the file has no record for pass uncorrected, with one warning.
TEST(TransformLog, FramesWithoutARecordPassWithOneWarning) {
    TempFile f("short.csv");
    const auto frames = shaky_clip({320, 240}, 20);
    StabilizerConfig write_cfg;
    write_cfg.transform_output = f.path;
    run(write_cfg, std::vector<cv::Mat>(frames.begin(), frames.begin() + 10));

    StabilizerConfig read_cfg;
    read_cfg.transform_input = f.path;
    int warnings = 0;
    Stabilizer stab(read_cfg,
                    [&](LogLevel l, const std::string&) { warnings += l == LogLevel::Warning; });
    EXPECT_EQ(stab.latency_frames(), 0);
    int corrected = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        stab.push(frames[i], LumaSource::Grey, std::int64_t(i) * 33333333);
        const auto r = stab.pop();
        ASSERT_TRUE(r) << "correction mode holds nothing";
        if (i >= 10) {
            EXPECT_TRUE(r->applied().is_identity()) << i;
        }
        corrected += !r->applied().is_identity();
    }
    EXPECT_GT(corrected, 5);
    EXPECT_EQ(warnings, 1);
}

// A missing or malformed input file fails the construction (the element's
// state change).
TEST(TransformLog, AnUnreadableInputFailsTheStabilizer) {
    StabilizerConfig cfg;
    cfg.transform_input = temp_path("missing.csv");
    EXPECT_THROW(Stabilizer{cfg}, TransformFileError);
}
