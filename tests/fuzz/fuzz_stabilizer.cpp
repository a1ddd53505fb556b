// libFuzzer harness over the core: a StabilizerConfig, a small frame size and
// 2-4 frames, all decoded from the input bytes, pushed through a Stabilizer
// and rendered. Fails (abort) when a reported motion, path, correction or
// zoom is not finite, a confidence is outside 0..1 or a correction beyond
// the configured limits, or when any exception escapes other than the
// std::invalid_argument of a rejected configuration.
//
// Build and run: scripts/fuzz.sh (docs/reliability.md, "Fuzzing").

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>

#include <opencv2/core.hpp>

#include "disstab/config.hpp"
#include "disstab/stabilizer.hpp"

using namespace disstab;

namespace {

[[noreturn]] void fail(const char* what, std::uint64_t index, double value) {
    std::fprintf(stderr, "fuzz_stabilizer: %s of frame %llu is not finite (%g)\n", what,
                 static_cast<unsigned long long>(index), value);
    std::abort();
}

void check(const char* what, std::uint64_t index, double v) {
    if (!std::isfinite(v)) fail(what, index, v);
}

void check(const char* what, std::uint64_t index, const RigidTransform& t) {
    check(what, index, t.dx_px);
    check(what, index, t.dy_px);
    check(what, index, t.angle_rad);
}

void check_limit(const char* what, std::uint64_t index, double v, double limit) {
    if (limit >= 0 && std::fabs(v) > limit * (1 + 1e-12)) {
        std::fprintf(stderr, "fuzz_stabilizer: %s of frame %llu is %g, beyond its limit %g\n", what,
                     static_cast<unsigned long long>(index), v, limit);
        std::abort();
    }
}

// config: the stabilizer's configuration when the result was popped.
void check_result(const FrameResult& r, const StabilizerConfig& config) {
    check("estimate.motion", r.index, r.estimate.motion);
    check("estimate.confidence", r.index, r.estimate.confidence);
    check("estimate.scale", r.index, r.estimate.scale);
    check("raw_path", r.index, r.raw_path);
    check("smoothed_path", r.index, r.smoothed_path);
    check("correction", r.index, r.correction);
    check("zoom", r.index, r.zoom);
    check("raw_zoom", r.index, r.raw_zoom);
    check("smoothed_zoom", r.index, r.smoothed_zoom);
    if (r.zoom <= 0.0) fail("zoom (not positive)", r.index, r.zoom);
    if (!(r.estimate.confidence >= 0.0 && r.estimate.confidence <= 1.0))
        fail("estimate.confidence (outside 0..1)", r.index, r.estimate.confidence);
    // The limits hold for every correction (before the border zoom).
    check_limit("correction.dx_px", r.index, r.correction.dx_px, config.limits.max_shift_x_px);
    check_limit("correction.dy_px", r.index, r.correction.dy_px, config.limits.max_shift_y_px);
    if (config.limits.max_angle_deg >= 0)
        check_limit("correction angle (deg)", r.index, deg_from_rad(r.correction.angle_rad),
                    config.limits.max_angle_deg);
}

// A double from a small set of edge values or a range: most inputs stay in
// range, a few probe what the configuration must refuse or survive.
double edgy(FuzzedDataProvider& in, double lo, double hi) {
    const int pick = in.ConsumeIntegralInRange(0, 15);
    switch (pick) {
        case 0:
            return 0.0;
        case 1:
            return -1.0;
        case 2:
            return lo;
        case 3:
            return hi;
        case 4:
            return hi * 10.0;
        default:
            return in.ConsumeFloatingPointInRange(lo, hi);
    }
}

StabilizerConfig decode_config(FuzzedDataProvider& in) {
    StabilizerConfig c;
    c.threads = 1;  // deterministic and cheap; the output does not depend on it
    c.method = static_cast<MethodKind>(in.ConsumeIntegralInRange(0, 4));
    c.smoother = static_cast<SmootherKind>(in.ConsumeIntegralInRange(0, 2));
    c.lookahead_frames = in.ConsumeIntegralInRange(0, 5);
    c.compensation = static_cast<CompensationKind>(in.ConsumeIntegralInRange(0, 1));
    c.tripod = in.ConsumeIntegralInRange(0, 7) == 0;
    c.motion_model = static_cast<MotionModel>(in.ConsumeIntegralInRange(0, 2));
    c.border.kind = static_cast<BorderKind>(in.ConsumeIntegralInRange(0, 5));
    c.border.zoom_percent = edgy(in, 0.0, 100.0);
    c.border.zoom_speed_percent = edgy(in, 0.0, 5.0);
    c.border.max_zoom_percent = edgy(in, 0.0, 100.0);
    c.border.warmup_frames = in.ConsumeIntegralInRange(0, 4);
    c.border.hold_frames = in.ConsumeIntegralInRange(0, 4);
    // Mostly (0, 1]; sometimes a value the stabilizer must refuse.
    switch (in.ConsumeIntegralInRange(0, 15)) {
        case 0:
            c.analysis_scale = 0.0;
            break;
        case 1:
            c.analysis_scale = 1.5;
            break;
        case 2:
            c.analysis_scale = std::nan("");
            break;
        case 3:
            c.analysis_scale = 1.0;
            break;
        default:
            c.analysis_scale = in.ConsumeFloatingPointInRange(0.05, 1.0);
            break;
    }
    c.analysis_max_px = in.ConsumeBool() ? 480 : in.ConsumeIntegralInRange(0, 96);
    // The element always uses 32; the core takes any value, and tiny frames
    // are where the estimators' edge cases are.
    c.min_analysis_px = in.ConsumeBool() ? 32 : in.ConsumeIntegralInRange(1, 40);
    c.min_confidence = in.ConsumeFloatingPointInRange(0.0, 1.0);
    if (in.ConsumeBool()) {
        c.limits.max_shift_x_px = edgy(in, 0.0, 50.0);
        c.limits.max_shift_y_px = edgy(in, 0.0, 50.0);
        c.limits.max_angle_deg = edgy(in, 0.0, 20.0);
    }
    c.reference.min_confidence = in.ConsumeFloatingPointInRange(0.0, 1.0);
    c.reference.max_offset_fraction = in.ConsumeFloatingPointInRange(0.0, 1.0);
    c.kmeans.flow =
        static_cast<DenseFlowKind>(in.ConsumeIntegralInRange(0, int(DenseFlowKind::DISSparse)));
    c.kmeans.dis_preset = in.ConsumeIntegralInRange(0, 2);
    c.kalman.process_noise = edgy(in, 1e-6, 1.0);
    c.kalman.measurement_noise = edgy(in, 1e-3, 100.0);
    c.kalman.adaptive = in.ConsumeBool();
    return c;
}

enum class Layout { Grey, I420, RGBA, BGRA };

struct Frame {
    std::vector<cv::Mat> planes;  // Y (or the packed plane), then U, V for I420
};

// Frame 0 from the bytes (repeated when they run out); each later frame is
// frame 0 shifted by a decoded motion plus some per-pixel noise, so that the
// estimators see motion they can measure as well as garbage.
std::vector<Frame> decode_frames(FuzzedDataProvider& in, Layout layout, cv::Size size, int count) {
    const int cw = (size.width + 1) / 2, ch = (size.height + 1) / 2;
    const int packed_type = layout == Layout::RGBA || layout == Layout::BGRA ? CV_8UC4 : CV_8UC1;
    const std::vector<std::uint8_t> pool = in.ConsumeBytes<std::uint8_t>(
        in.ConsumeIntegralInRange<std::size_t>(0, std::size_t(size.area()) * 4));
    auto fill = [&](cv::Mat& m, std::size_t salt) {
        std::size_t k = salt;
        for (int y = 0; y < m.rows; ++y) {
            std::uint8_t* row = m.ptr<std::uint8_t>(y);
            for (int x = 0; x < m.cols * m.channels(); ++x, ++k)
                row[x] =
                    pool.empty() ? std::uint8_t(k * 37 + (k >> 3) * 11) : pool[k % pool.size()];
        }
    };
    Frame first;
    first.planes.emplace_back(size, packed_type);
    fill(first.planes[0], 0);
    if (layout == Layout::I420) {
        first.planes.emplace_back(cv::Size(cw, ch), CV_8UC1);
        first.planes.emplace_back(cv::Size(cw, ch), CV_8UC1);
        fill(first.planes[1], 7);
        fill(first.planes[2], 13);
    }
    std::vector<Frame> frames{first};
    for (int i = 1; i < count; ++i) {
        const int dx = in.ConsumeIntegralInRange(-8, 8), dy = in.ConsumeIntegralInRange(-8, 8);
        const int noise =
            in.ConsumeIntegralInRange(0, 3) == 0 ? 255 : in.ConsumeIntegralInRange(0, 8);
        Frame f;
        for (const cv::Mat& p : first.planes) {
            const int sx = p.cols == size.width ? 1 : 2, sy = p.rows == size.height ? 1 : 2;
            cv::Mat m(p.size(), p.type());
            const int n = p.channels();
            for (int y = 0; y < m.rows; ++y) {
                const int yy = std::min(std::max(y - dy / sy, 0), p.rows - 1);
                for (int x = 0; x < m.cols; ++x) {
                    const int xx = std::min(std::max(x - dx / sx, 0), p.cols - 1);
                    for (int c = 0; c < n; ++c) {
                        int v = p.ptr<std::uint8_t>(yy)[xx * n + c];
                        if (noise > 0)
                            v += int((unsigned(x * 131 + y * 71 + c * 29 + i * 17) * 2654435761u) >>
                                     24) %
                                     (2 * noise + 1) -
                                 noise;
                        m.ptr<std::uint8_t>(y)[x * n + c] = cv::saturate_cast<std::uint8_t>(v);
                    }
                }
            }
            f.planes.push_back(m);
        }
        frames.push_back(f);
    }
    return frames;
}

std::vector<PlaneFormat> plane_formats(Layout layout) {
    if (layout == Layout::I420)
        return {{{1, 1}, cv::Scalar(16)}, {{2, 2}, cv::Scalar(128)}, {{2, 2}, cv::Scalar(128)}};
    if (layout == Layout::Grey) return {{{1, 1}, cv::Scalar(16)}};
    return {{{1, 1}, cv::Scalar(0, 0, 0, 255)}};
}

LumaSource luma_source(Layout layout) {
    switch (layout) {
        case Layout::RGBA:
            return LumaSource::RGBA;
        case Layout::BGRA:
            return LumaSource::BGRA;
        default:
            return LumaSource::Grey;
    }
}

void pop_and_render(Stabilizer& stab, const std::vector<Frame>& frames, Layout layout,
                    std::uint64_t& rendered) {
    const std::vector<PlaneFormat> formats = plane_formats(layout);
    while (auto r = stab.pop()) {
        check_result(*r, stab.config());
        if (r->index >= frames.size()) fail("index (out of range)", r->index, double(r->index));
        const Frame& f = frames[r->index];
        std::vector<cv::Mat> out;
        for (const cv::Mat& p : f.planes) out.emplace_back(p.size(), p.type(), cv::Scalar::all(1));
        stab.render(*r, f.planes, out, formats);
        ++rendered;
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    FuzzedDataProvider in(data, size);
    const StabilizerConfig config = decode_config(in);
    const cv::Size frame_size(in.ConsumeIntegralInRange(1, 96), in.ConsumeIntegralInRange(1, 96));
    const int count = in.ConsumeIntegralInRange(2, 4);
    const Layout layout = static_cast<Layout>(in.ConsumeIntegralInRange(0, 3));
    // Events between frames: 0 none, 1 discontinuity, 2 a new configuration.
    std::vector<int> events;
    for (int i = 0; i < count; ++i)
        events.push_back(in.ConsumeIntegralInRange(0, 7) < 6 ? 0 : in.ConsumeIntegralInRange(1, 2));
    const StabilizerConfig second = decode_config(in);
    const std::vector<Frame> frames = decode_frames(in, layout, frame_size, count);

    std::unique_ptr<Stabilizer> stab;
    try {
        stab = std::make_unique<Stabilizer>(config);
    } catch (const std::invalid_argument&) {
        return 0;  // a rejected configuration
    }
    std::uint64_t pushed = 0, rendered = 0;
    for (int i = 0; i < count; ++i) {
        if (events[i] == 1) stab->discontinuity();
        if (events[i] == 2) {
            // As the element does: a rebuild drops held frames, so finish them first.
            if (needs_rebuild(stab->config(), second)) {
                stab->drain();
                pop_and_render(*stab, frames, layout, rendered);
            }
            try {
                stab->configure(second);
            } catch (const std::invalid_argument&) {
                return 0;
            }
        }
        stab->push(frames[i].planes[0], luma_source(layout), std::int64_t(i) * 33'333'333);
        ++pushed;
        pop_and_render(*stab, frames, layout, rendered);
    }
    stab->drain();
    pop_and_render(*stab, frames, layout, rendered);
    if (rendered != pushed) {
        std::fprintf(stderr, "fuzz_stabilizer: %llu frames pushed, %llu came out\n",
                     static_cast<unsigned long long>(pushed),
                     static_cast<unsigned long long>(rendered));
        std::abort();
    }
    return 0;
}
