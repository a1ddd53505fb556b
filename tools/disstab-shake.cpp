// disstab-shake: applies known camera shake to a still image, a video or the
// project's synthetic texture, and writes the shaken clip, the ground truth
// (the same truth.csv columns as disstab-make-sample) and optionally the
// unshaken render along the intended path (the reference for the residual
// jitter of a stabilizer). Deterministic for a given seed.
//
//   disstab-shake (--synthetic | --input FILE) [--profile NAME] [--out shaken.avi]
//                 [--truth truth.csv] [--clean clean.avi] [--meta meta.json] ...
//
// See usage() for every option and the presets.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "disstab/rigid_transform.hpp"
#include "synthetic/shake_presets.hpp"
#include "synthetic/synthetic_scene.hpp"

namespace {

namespace synth = disstab::synth;
using disstab::RigidTransform;

[[noreturn]] void die(const std::string& text) {
    std::fprintf(stderr, "disstab-shake: %s\n", text.c_str());
    std::exit(2);
}

// ---------------------------------------------------------------- presets

// src/synthetic/shake_presets.cpp holds them (the true-path benches use them too).

using Preset = synth::ShakePreset;
using synth::ObjectLayout;
using synth::SceneLook;
const std::vector<Preset>& presets() {
    return synth::shake_presets();
}
const Preset* find_preset(const std::string& name) {
    return synth::find_shake_preset(name);
}

void usage(std::FILE* to) {
    std::fprintf(
        to,
        "usage: disstab-shake (--synthetic | --input FILE) [options]\n"
        "Applies known camera shake to an image, a video or the synthetic texture.\n"
        "Source:\n"
        "  --synthetic          the project's procedural texture (SyntheticScene's)\n"
        "  --input FILE         a still image (cv::imread) or a video (cv::VideoCapture);\n"
        "                       for a video, frame n of the source is shaken; the truth\n"
        "                       is then the added shake on top of the source's own motion\n"
        "Outputs (.y4m: raw 4:2:0 YUV4MPEG2, lossless, for ffmpeg; anything else:\n"
        "MJPG AVI, readable by GStreamer's decodebin and ffmpeg):\n"
        "  --out FILE           shaken clip                          [shaken.avi]\n"
        "  --truth FILE         ground truth CSV                     [truth.csv]\n"
        "  --clean FILE         the same scene along the intended path only (no shake)\n"
        "  --meta FILE          JSON: parameters, margin, measured shake RMS\n"
        "Clip:\n"
        "  --profile NAME       shake preset (below)                 [handheld-walk]\n"
        "  --frames N           frames [150; a video: all of its frames]\n"
        "  --size WxH           even, >= 64x48 [640x480; an input: its size]\n"
        "  --fps F              [30; a video: its frame rate]\n"
        "  --seed N             shake, texture and object seed       [1]\n"
        "  --objects N          moving objects 0..3 [preset's]; they move in the scene,\n"
        "                       so they shake with it and are steady in the clean render\n"
        "  --grey               greyscale output\n"
        "  --zoom PCT|auto      zoom of an input over a cover fit, percent; auto: the\n"
        "                       least that leaves no border anywhere in the clip [auto]\n"
        "  --allow-borders      accept a --zoom too small for the shake (edges repeat)\n"
        "  --quality Q          MJPG quality 1..100                  [95]\n"
        "  --no-scale           do not scale preset amplitudes with the width\n"
        "Shake overrides (after the preset; px and px/frame at the output size):\n"
        "  --jitter-px X        RMS band-limited translation jitter, px (each axis)\n"
        "  --jitter-deg X       RMS rotation jitter, degrees\n"
        "  --correlation X      jitter correlation time (AR(1) time constant), frames\n"
        "  --vib-hz F           sinusoidal vibration frequency, Hz (< fps/2)\n"
        "  --vib-px X[,Y]       vibration amplitude, px (x and y)\n"
        "  --vib-deg X          vibration rotation amplitude, degrees\n"
        "  --pan-px X[,Y]       intended pan, px/frame\n"
        "  --pan-start N        the pan starts at frame N (a velocity step)\n"
        "  --sway-px X          intended slow horizontal sway amplitude, px\n"
        "  --sway-period N      sway period, frames\n"
        "Look overrides:\n"
        "  --contrast X         synthetic background contrast, 1 = as generated\n"
        "  --noise X            sensor noise, grey levels RMS (shaken clip only)\n"
        "  --shutter X          motion blur: exposure as a fraction of the frame interval\n"
        "Presets (at 640 px wide; amplitudes scale with width/640 unless --no-scale):\n");
    for (const auto& p : presets()) {
        const auto& s = p.profile;
        std::fprintf(to,
                     "  %-15s %s\n"
                     "                  jitter %.2g px %.2g deg RMS, correlation %.2g frames;"
                     " vibration %.2g Hz %.2g,%.2g px %.2g deg;\n"
                     "                  pan %.2g,%.2g px/frame from frame %d; sway %.2g px"
                     " period %.0f frames; objects %d\n",
                     p.name, p.what, s.jitter_px, s.jitter_deg, s.correlation_frames,
                     s.vibration_hz, s.vibration_px.x, s.vibration_px.y, s.vibration_deg,
                     s.pan_px_per_frame.x, s.pan_px_per_frame.y, s.pan_start_frame, s.sway_px,
                     s.sway_period_frames, p.objects);
        const SceneLook& l = p.look;
        if (l.contrast != 1.0 || l.noise_grey > 0 || l.shutter > 0 || l.fps != 30.0 ||
            l.layout != ObjectLayout::Standard || s.whip_start_frame >= 0)
            std::fprintf(to,
                         "                  %g fps; background contrast %.2g; noise %.2g grey;"
                         " shutter %.2g; %s objects%s\n",
                         l.fps, l.contrast, l.noise_grey, l.shutter,
                         l.layout == ObjectLayout::Large ? "large" : "standard",
                         s.whip_start_frame >= 0 ? "; whip pan" : "");
    }
    std::fprintf(to,
                 "truth.csv columns: frame,pose_x,pose_y,pose_theta_deg,intended_x,intended_y,\n"
                 "intended_theta_deg,motion_dx,motion_dy,motion_dtheta_deg: the camera pose (a\n"
                 "scene point p appears at pose(p) about the frame centre), the intended pose,\n"
                 "and the image motion from the previous frame (zero for frame 0); px, degrees.\n"
                 "The source is cropped with a margin so that no frame shows a border; the\n"
                 "margin is printed and written to --meta.\n");
}

// ---------------------------------------------------------------- options

struct Options {
    bool synthetic = false;
    std::string input;
    std::string out = "shaken.avi";
    std::string truth = "truth.csv";
    std::string clean;
    std::string meta;
    std::string profile = "handheld-walk";
    std::optional<int> frames;
    std::optional<cv::Size> size;
    std::optional<double> fps;
    std::uint64_t seed = 1;
    std::optional<int> objects;
    bool colour = true;
    std::optional<double> zoom_pct;  // empty: auto
    bool allow_borders = false;
    int quality = 95;
    bool scale = true;
    // overrides
    std::optional<double> jitter_px, jitter_deg, correlation, vib_hz, vib_deg, sway_px, sway_period;
    std::optional<cv::Point2d> vib_px, pan_px;
    std::optional<int> pan_start;
    std::optional<double> contrast, noise, shutter;
};

double to_double(const std::string& opt, const std::string& v) {
    try {
        std::size_t used = 0;
        double d = std::stod(v, &used);
        if (used != v.size() || !std::isfinite(d)) throw std::invalid_argument(v);
        return d;
    } catch (const std::exception&) {
        die(opt + ": not a number: '" + v + "'");
    }
}

long long to_int(const std::string& opt, const std::string& v) {
    try {
        std::size_t used = 0;
        long long i = std::stoll(v, &used, 10);
        if (used != v.size()) throw std::invalid_argument(v);
        return i;
    } catch (const std::exception&) {
        die(opt + ": not an integer: '" + v + "'");
    }
}

cv::Point2d to_pair(const std::string& opt, const std::string& v) {
    const auto comma = v.find(',');
    if (comma == std::string::npos) return {to_double(opt, v), 0.0};
    return {to_double(opt, v.substr(0, comma)), to_double(opt, v.substr(comma + 1))};
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        std::string value;
        const auto eq = a.find('=');
        const bool has_inline = a.rfind("--", 0) == 0 && eq != std::string::npos;
        if (has_inline) {
            value = a.substr(eq + 1);
            a = a.substr(0, eq);
        }
        auto next = [&]() -> std::string {
            if (has_inline) return value;
            if (i + 1 >= argc) die(a + " needs a value");
            return argv[++i];
        };
        if (a == "-h" || a == "--help") {
            usage(stdout);
            std::exit(0);
        } else if (a == "--synthetic") {
            o.synthetic = true;
        } else if (a == "--input" || a == "-i") {
            o.input = next();
        } else if (a == "--out" || a == "-o") {
            o.out = next();
        } else if (a == "--truth") {
            o.truth = next();
        } else if (a == "--clean") {
            o.clean = next();
        } else if (a == "--meta") {
            o.meta = next();
        } else if (a == "--profile") {
            o.profile = next();
        } else if (a == "--frames" || a == "-n") {
            o.frames = static_cast<int>(to_int(a, next()));
        } else if (a == "--size") {
            const std::string v = next();
            int w = 0, h = 0;
            char x = 0, extra = 0;
            if (std::sscanf(v.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 ||
                (x != 'x' && x != 'X'))
                die("--size: expected WxH, got '" + v + "'");
            o.size = cv::Size(w, h);
        } else if (a == "--fps") {
            o.fps = to_double(a, next());
        } else if (a == "--seed") {
            o.seed = static_cast<std::uint64_t>(to_int(a, next()));
        } else if (a == "--objects") {
            o.objects = static_cast<int>(to_int(a, next()));
        } else if (a == "--grey" || a == "--gray") {
            o.colour = false;
        } else if (a == "--zoom") {
            const std::string v = next();
            if (v == "auto")
                o.zoom_pct.reset();
            else
                o.zoom_pct = to_double(a, v);
        } else if (a == "--allow-borders") {
            o.allow_borders = true;
        } else if (a == "--quality") {
            o.quality = static_cast<int>(to_int(a, next()));
        } else if (a == "--no-scale") {
            o.scale = false;
        } else if (a == "--jitter-px") {
            o.jitter_px = to_double(a, next());
        } else if (a == "--jitter-deg") {
            o.jitter_deg = to_double(a, next());
        } else if (a == "--correlation") {
            o.correlation = to_double(a, next());
        } else if (a == "--vib-hz") {
            o.vib_hz = to_double(a, next());
        } else if (a == "--vib-px") {
            o.vib_px = to_pair(a, next());
        } else if (a == "--vib-deg") {
            o.vib_deg = to_double(a, next());
        } else if (a == "--pan-px") {
            o.pan_px = to_pair(a, next());
        } else if (a == "--pan-start") {
            o.pan_start = static_cast<int>(to_int(a, next()));
        } else if (a == "--sway-px") {
            o.sway_px = to_double(a, next());
        } else if (a == "--sway-period") {
            o.sway_period = to_double(a, next());
        } else if (a == "--contrast") {
            o.contrast = to_double(a, next());
        } else if (a == "--noise") {
            o.noise = to_double(a, next());
        } else if (a == "--shutter") {
            o.shutter = to_double(a, next());
        } else {
            usage(stderr);
            die("unknown argument '" + a + "'");
        }
    }
    if (o.synthetic == !o.input.empty()) die("give exactly one of --synthetic and --input FILE");
    if (!find_preset(o.profile)) die("unknown --profile '" + o.profile + "' (see --help)");
    if (o.frames && *o.frames < 1) die("--frames must be at least 1");
    if (o.size &&
        (o.size->width < 64 || o.size->height < 48 || o.size->width % 2 || o.size->height % 2))
        die("--size must be even and at least 64x48");
    if (o.fps && !(*o.fps > 0.0)) die("--fps must be positive");
    if (o.objects && (*o.objects < 0 || *o.objects > 3)) die("--objects must be 0..3");
    if (o.quality < 1 || o.quality > 100) die("--quality must be 1..100");
    if (o.zoom_pct && !(*o.zoom_pct >= 0.0 && *o.zoom_pct <= 400.0)) die("--zoom must be 0..400");
    for (const auto* v :
         {&o.jitter_px, &o.jitter_deg, &o.correlation, &o.vib_hz, &o.vib_deg, &o.sway_px})
        if (*v && **v < 0) die("shake amplitudes, frequencies and times must not be negative");
    if (o.sway_period && !(*o.sway_period > 0)) die("--sway-period must be positive");
    if (o.contrast && !(*o.contrast >= 0 && *o.contrast <= 1)) die("--contrast must be 0..1");
    if (o.noise && !(*o.noise >= 0)) die("--noise must not be negative");
    if (o.shutter && !(*o.shutter >= 0 && *o.shutter <= 1)) die("--shutter must be 0..1");
    if (o.out.empty() || o.truth.empty()) die("--out and --truth must not be empty");
    return o;
}

// ---------------------------------------------------------------- video out

bool ends_with_ci(const std::string& s, const std::string& suffix) {
    if (s.size() < suffix.size()) return false;
    for (std::size_t i = 0; i < suffix.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) !=
            std::tolower(static_cast<unsigned char>(suffix[i])))
            return false;
    return true;
}

// MJPG AVI through OpenCV's own writer, or YUV4MPEG2 written here.
class VideoOut {
public:
    VideoOut(const std::string& path, cv::Size size, double fps, bool colour, int quality)
        : path_(path), colour_(colour) {
        if (ends_with_ci(path, ".y4m")) {
            y4m_.open(path, std::ios::binary);
            if (!y4m_) die("cannot open '" + path + "' for writing");
            int num = 0, den = 1;
            rational(fps, num, den);
            // 4:2:0 with centred chroma (what cv::cvtColor's I420 produces),
            // limited range BT.601.
            y4m_ << "YUV4MPEG2 W" << size.width << " H" << size.height << " F" << num << ":" << den
                 << " Ip A1:1 C420jpeg XYSCSS=420JPEG XCOLORRANGE=LIMITED\n";
        } else {
            const std::vector<int> params{cv::VIDEOWRITER_PROP_IS_COLOR, colour ? 1 : 0};
            writer_.open(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         fps, size, params);
            if (!writer_.isOpened()) die("cannot open '" + path + "' for writing (MJPG AVI)");
            writer_.set(cv::VIDEOWRITER_PROP_QUALITY, quality);
        }
    }

    void write(const cv::Mat& frame) {
        if (y4m_.is_open()) {
            cv::Mat bgr = frame, i420;
            if (frame.channels() == 1) cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
            cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);
            y4m_ << "FRAME\n";
            y4m_.write(reinterpret_cast<const char*>(i420.data),
                       static_cast<std::streamsize>(i420.total() * i420.elemSize()));
        } else {
            cv::Mat f = frame;
            if (!colour_ && frame.channels() == 3) cv::cvtColor(frame, f, cv::COLOR_BGR2GRAY);
            writer_.write(f);
        }
    }

    void close() {
        if (y4m_.is_open()) {
            y4m_.close();
            if (!y4m_) die("error writing '" + path_ + "'");
        } else {
            writer_.release();
        }
    }

private:
    static void rational(double fps, int& num, int& den) {
        for (int d : {1, 1001, 1000, 100000}) {
            const double n = fps * d;
            if (std::fabs(n - std::round(n)) < 1e-6 * d || d == 100000) {
                num = static_cast<int>(std::lround(n));
                den = d;
                return;
            }
        }
    }

    std::string path_;
    bool colour_;
    cv::VideoWriter writer_;
    std::ofstream y4m_;
};

// ---------------------------------------------------------------- objects

// An object that moves in the scene: `rect` is where the clean (intended
// path) render shows it in frame 0, `velocity` its motion in that render.
struct SceneObject {
    cv::Rect2d rect;
    cv::Point2d velocity;
    cv::Mat texture;  // CV_8UC3 or CV_8UC1, rect-sized
    // A hand's back-and-forth on top: amplitude (px) and period (frames).
    cv::Point2d sway_px{0.0, 0.0};
    cv::Point2d sway_period{1.0, 1.0};

    cv::Point2d position(int n) const {
        return {rect.x + velocity.x * n + sway_px.x * std::sin(2 * M_PI * n / sway_period.x),
                rect.y + velocity.y * n + sway_px.y * std::sin(2 * M_PI * n / sway_period.y)};
    }
};

std::vector<SceneObject> make_objects(int count, cv::Size size, int frames, std::uint64_t seed,
                                      bool colour, ObjectLayout layout) {
    const double w = size.width, h = size.height;
    const double span = std::max(frames - 1, 1);
    if (layout == ObjectLayout::Large && count > 0) {
        // A printed box held up to the camera: 0.70 x 0.72 of the frame
        // (50%), centred, shaken by the hand that holds it, 3% of the width
        // left and right and 2% of the height up and down (up to 4 px/frame
        // of its own motion at 640x480), with the strongest texture in the
        // scene. The frame's edges stay background.
        SceneObject o;
        o.rect = cv::Rect2d(0.15 * w, 0.14 * h, 0.70 * w, 0.72 * h);
        o.sway_px = cv::Point2d(0.03 * w, 0.02 * h);
        o.sway_period = cv::Point2d(30.0, 23.0);
        const cv::Size ts(int(std::ceil(o.rect.width)), int(std::ceil(o.rect.height)));
        const std::uint64_t tseed = seed * 1000 + 11;
        o.texture =
            colour ? synth::textured_colour_image(ts, tseed) : synth::textured_image(ts, tseed);
        return {o};
    }
    struct Layout {
        double x, y, w, h, vx, vy;
    };
    // Fractions of the frame; velocities cross most of it over the clip.
    const Layout layouts[3] = {
        {0.04, 0.50, 0.36, 0.36, 0.55, -0.12},  // large, left to right (~13%)
        {0.78, 0.08, 0.17, 0.20, -0.60, 0.25},  // medium, right to left (~3%)
        {0.42, 0.02, 0.13, 0.24, 0.08, 0.45},   // tall, top to bottom (~3%)
    };
    std::vector<SceneObject> objects;
    for (int i = 0; i < count; ++i) {
        const Layout& l = layouts[i];
        SceneObject o;
        o.rect = cv::Rect2d(l.x * w, l.y * h, l.w * w, l.h * h);
        o.velocity = cv::Point2d(l.vx * w / span, l.vy * h / span);
        const cv::Size ts(std::max(2, int(std::ceil(o.rect.width))),
                          std::max(2, int(std::ceil(o.rect.height))));
        const std::uint64_t tseed = seed * 1000 + 11 + 12 * i;
        o.texture =
            colour ? synth::textured_colour_image(ts, tseed) : synth::textured_image(ts, tseed);
        objects.push_back(o);
    }
    return objects;
}

// ---------------------------------------------------------------- renderer

// The scene is a "plane" image (the synthetic texture, or the source image
// or video frame resized); a scene point u (in frame coordinates of the
// unshaken view) is plane pixel u - fc + pc - centre. Frame n seen with
// camera pose P shows scene point inverse(P)(q) at frame point q.
class Renderer {
public:
    Renderer(cv::Size size, cv::Point2d centre, std::vector<SceneObject> objects)
        : size_(size),
          fc_(disstab::frame_centre(size)),
          centre_(centre),
          objects_(std::move(objects)) {}

    // Render `plane` through pose `pose` for frame n whose intended pose is
    // `intended` (objects live in the scene: the clean view shows them at
    // rect + n * velocity).
    cv::Mat render(const cv::Mat& plane, const RigidTransform& pose, const RigidTransform& intended,
                   int n) const {
        const cv::Point2d pc = disstab::frame_centre(plane.size());
        cv::Matx23d m = disstab::to_matrix(disstab::inverse(pose), fc_);
        m(0, 2) += pc.x - fc_.x - centre_.x;
        m(1, 2) += pc.y - fc_.y - centre_.y;
        cv::Mat frame;
        cv::warpAffine(plane, frame, cv::Mat(m), size_, cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                       cv::BORDER_REPLICATE);
        if (objects_.empty()) return frame;

        // Clean-view coordinates to this view: pose after inverse(intended).
        const RigidTransform t = disstab::compose(pose, disstab::inverse(intended));
        const cv::Matx23d tm = disstab::to_matrix(t, fc_);
        const cv::Rect bounds(cv::Point(0, 0), size_);
        for (const auto& o : objects_) {
            const cv::Point2d at = o.position(n);
            const double x0 = at.x, y0 = at.y;
            // texture pixel (a, b) -> clean-view point (x0 + a, y0 + b) -> t.
            cv::Matx23d a = tm;
            a(0, 2) += tm(0, 0) * x0 + tm(0, 1) * y0;
            a(1, 2) += tm(1, 0) * x0 + tm(1, 1) * y0;
            // Only the part of the frame the object covers.
            const std::vector<cv::Point2f> corners = {
                {0.f, 0.f},
                {float(o.texture.cols), 0.f},
                {0.f, float(o.texture.rows)},
                {float(o.texture.cols), float(o.texture.rows)}};
            std::vector<cv::Point2f> mapped;
            cv::transform(corners, mapped, cv::Mat(a));
            cv::Rect box = cv::boundingRect(mapped);
            box = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) & bounds;
            if (box.empty()) continue;
            a(0, 2) -= box.x;
            a(1, 2) -= box.y;
            cv::Mat tex, mask;
            // The texture's own edge values under the mask's soft edge.
            cv::warpAffine(o.texture, tex, cv::Mat(a), box.size(), cv::INTER_LINEAR,
                           cv::BORDER_REPLICATE);
            const cv::Mat ones(o.texture.size(), CV_32F, cv::Scalar(1.0));
            cv::warpAffine(ones, mask, cv::Mat(a), box.size(), cv::INTER_LINEAR,
                           cv::BORDER_CONSTANT);
            cv::Mat texf, roi;
            tex.convertTo(texf, CV_32F);
            frame(box).convertTo(roi, CV_32F);
            if (roi.channels() == 3) {
                const cv::Mat ch[3] = {mask, mask, mask};
                cv::merge(ch, 3, mask);
            }
            // Anti-aliased edges: roi * (1 - mask) + tex * mask.
            roi += (texf - roi).mul(mask);
            roi.convertTo(frame(box), frame.type());
        }
        return frame;
    }

private:
    cv::Size size_;
    cv::Point2d fc_;
    cv::Point2d centre_;
    std::vector<SceneObject> objects_;
};

// ---------------------------------------------------------------- helpers

// Scene points (relative to the frame centre) seen by the frame corners
// over a set of paths: the extent of the scene the clip needs.
void scene_extent(const std::vector<const std::vector<RigidTransform>*>& paths, cv::Size size,
                  cv::Point2d& lo, cv::Point2d& hi) {
    const cv::Point2d fc = disstab::frame_centre(size);
    const cv::Point2d corners[4] = {{0.0, 0.0},
                                    {size.width - 1.0, 0.0},
                                    {0.0, size.height - 1.0},
                                    {size.width - 1.0, size.height - 1.0}};
    lo = {1e300, 1e300};
    hi = {-1e300, -1e300};
    for (const auto* path : paths)
        for (const auto& pose : *path) {
            const RigidTransform inv = disstab::inverse(pose);
            for (const auto& q : corners) {
                const cv::Point2d u = disstab::apply(inv, q, fc) - fc;
                lo.x = std::min(lo.x, u.x);
                lo.y = std::min(lo.y, u.y);
                hi.x = std::max(hi.x, u.x);
                hi.y = std::max(hi.y, u.y);
            }
        }
}

std::string json_escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += c;
        }
    }
    return out;
}

cv::Mat to_output_format(const cv::Mat& src, bool colour) {
    cv::Mat m = src;
    if (m.depth() != CV_8U) {
        double lo = 0, hi = 0;
        cv::minMaxLoc(m.reshape(1), &lo, &hi);
        m.convertTo(m, CV_8U, hi > 255 ? 255.0 / hi : 1.0);
    }
    if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
    if (colour && m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
    if (!colour && m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
    return m;
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse(argc, argv);
    try {
        cv::setNumThreads(1);
        // ---- the source
        cv::Mat still;
        cv::VideoCapture cap;
        cv::Size source_size;
        double source_fps = 0.0;
        int source_frames = 0;
        if (!o.synthetic) {
            still = cv::imread(o.input, cv::IMREAD_UNCHANGED);
            if (still.empty()) {
                if (!cap.open(o.input)) die("cannot read '" + o.input + "' as an image or a video");
                cv::Mat first;
                if (!cap.read(first) || first.empty()) die("no frames in '" + o.input + "'");
                source_size = first.size();
                source_fps = cap.get(cv::CAP_PROP_FPS);
                source_frames = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT));
                cap.release();
                if (!cap.open(o.input)) die("cannot reopen '" + o.input + "'");
            } else {
                source_size = still.size();
            }
        }
        const bool video = cap.isOpened();
        cv::Size size = o.size.value_or(cv::Size(640, 480));
        if (!o.size && !o.synthetic)
            size = cv::Size(std::max(64, source_size.width & ~1),
                            std::max(48, source_size.height & ~1));
        const Preset& preset = *find_preset(o.profile);
        SceneLook look = preset.look;
        if (o.contrast) look.contrast = *o.contrast;
        if (o.noise) look.noise_grey = *o.noise;
        if (o.shutter) look.shutter = *o.shutter;
        const double fps =
            o.fps.value_or(video && source_fps > 0 && source_fps < 1000 ? source_fps : look.fps);
        int frames = o.frames.value_or(150);
        if (video && !o.frames && source_frames > 0) frames = source_frames;

        // ---- the shake
        synth::ShakeProfile profile = preset.profile;
        if (o.scale) synth::scale_to_width(profile, size.width);
        if (o.jitter_px) profile.jitter_px = *o.jitter_px;
        if (o.jitter_deg) profile.jitter_deg = *o.jitter_deg;
        if (o.correlation) profile.correlation_frames = *o.correlation;
        if (o.vib_hz) profile.vibration_hz = *o.vib_hz;
        if (o.vib_px) profile.vibration_px = *o.vib_px;
        if (o.vib_deg) profile.vibration_deg = *o.vib_deg;
        if (o.pan_px) profile.pan_px_per_frame = *o.pan_px;
        if (o.pan_start) profile.pan_start_frame = *o.pan_start;
        if (o.sway_px) profile.sway_px = *o.sway_px;
        if (o.sway_period) profile.sway_period_frames = *o.sway_period;
        profile.fps = fps;
        profile.seed = synth::profile_seed(o.seed);
        if (profile.vibration_hz >= fps / 2 &&
            (profile.vibration_px.x != 0 || profile.vibration_px.y != 0 ||
             profile.vibration_deg != 0))
            std::fprintf(stderr,
                         "disstab-shake: warning: vibration at %g Hz is at or above the "
                         "Nyquist frequency of %g fps (it aliases)\n",
                         profile.vibration_hz, fps);
        const int n_objects = o.objects.value_or(preset.objects);

        const std::vector<RigidTransform> poses = synth::camera_path(profile, frames);
        const std::vector<RigidTransform> intended = synth::intended_path(profile, frames);

        // ---- the margin: the scene extent both renders need, centred.
        cv::Point2d lo, hi;
        scene_extent({&poses, &intended}, size, lo, hi);
        const cv::Point2d centre((lo.x + hi.x) / 2, (lo.y + hi.y) / 2);
        const cv::Point2d half((hi.x - lo.x) / 2, (hi.y - lo.y) / 2);
        // Bicubic reads 2 pixels either side: keep 3 spare.
        const double pad = 3.0;
        cv::Size plane_size;
        double zoom_pct = 0.0, k = 1.0;  // k: output pixels per source pixel
        cv::Mat plane;
        if (o.synthetic) {
            plane_size = cv::Size(int(std::ceil(2 * (half.x + pad) + 1)),
                                  int(std::ceil(2 * (half.y + pad) + 1)));
            plane_size.width = std::max(plane_size.width, size.width);
            plane_size.height = std::max(plane_size.height, size.height);
            plane = o.colour ? synth::textured_colour_image(plane_size, o.seed)
                             : synth::textured_image(plane_size, o.seed);
            if (look.contrast != 1.0)
                plane.convertTo(plane, -1, look.contrast, look.mean_grey * (1.0 - look.contrast));
        } else {
            const double k0 = std::max(double(size.width) / source_size.width,
                                       double(size.height) / source_size.height);
            const double k_req = std::max((2 * (half.x + pad) + 1) / source_size.width,
                                          (2 * (half.y + pad) + 1) / source_size.height);
            if (o.zoom_pct) {
                k = k0 * (1 + *o.zoom_pct / 100.0);
                if (k < k_req && !o.allow_borders) {
                    char buf[256];
                    std::snprintf(buf, sizeof buf,
                                  "--zoom %g%% is too small for this shake: it needs %.1f%% "
                                  "(or pass --allow-borders)",
                                  *o.zoom_pct, 100.0 * (k_req / k0 - 1));
                    die(buf);
                }
            } else {
                k = std::max(k0, k_req);
            }
            zoom_pct = 100.0 * (k / k0 - 1);
            plane_size = cv::Size(int(std::lround(source_size.width * k)),
                                  int(std::lround(source_size.height * k)));
        }
        const cv::Point2d margin((plane_size.width - size.width) / 2.0,
                                 (plane_size.height - size.height) / 2.0);
        // Least distance, over the clip, between what a frame shows and the
        // plane's edge (negative: the edge shows, repeated).
        const double spare =
            std::min((plane_size.width - 1) / 2.0 - half.x, (plane_size.height - 1) / 2.0 - half.y);

        auto prepare = [&](const cv::Mat& src) {
            cv::Mat m = to_output_format(src, o.colour), r;
            if (m.size() == plane_size) return m;
            const bool shrink = plane_size.width < m.cols;
            cv::resize(m, r, plane_size, 0, 0, shrink ? cv::INTER_AREA : cv::INTER_CUBIC);
            return r;
        };
        if (!o.synthetic && !video) plane = prepare(still);

        const Renderer renderer(
            size, centre, make_objects(n_objects, size, frames, o.seed, o.colour, look.layout));
        // What the camera records for frame n: the scene at its pose, or,
        // with a shutter, the mean over the poses during the exposure (the
        // path interpolated linearly between frames, centred on frame n);
        // then the sensor noise.
        auto pose_at = [&](const std::vector<RigidTransform>& path, double t) {
            const int last = int(path.size()) - 1;
            const int i = std::clamp(int(std::floor(t)), 0, std::max(0, last - 1));
            const int j = std::min(i + 1, last);
            const double f = t - i;
            return RigidTransform{path[i].dx_px + f * (path[j].dx_px - path[i].dx_px),
                                  path[i].dy_px + f * (path[j].dy_px - path[i].dy_px),
                                  path[i].angle_rad + f * (path[j].angle_rad - path[i].angle_rad)};
        };
        auto record = [&](int n) {
            cv::Mat frame;
            if (look.shutter > 0 && frames > 1) {
                const int k = std::max(2, look.blur_samples);
                cv::Mat acc, f32;
                for (int s = 0; s < k; ++s) {
                    const double t = n + look.shutter * (double(s) / (k - 1) - 0.5);
                    renderer.render(plane, pose_at(poses, t), pose_at(intended, t), n)
                        .convertTo(f32, CV_32F);
                    if (acc.empty())
                        acc = f32.clone();
                    else
                        acc += f32;
                }
                acc.convertTo(frame, plane.depth() == CV_8U ? CV_8U : plane.depth(), 1.0 / k);
            } else {
                frame = renderer.render(plane, poses[n], intended[n], n);
            }
            if (look.noise_grey > 0) {
                cv::RNG rng(o.seed * 1000003ull + 7919ull * std::uint64_t(n) + 17);
                cv::Mat noise(frame.size(), CV_MAKETYPE(CV_32F, frame.channels()));
                rng.fill(noise, cv::RNG::NORMAL, 0.0, look.noise_grey);
                cv::Mat f32;
                frame.convertTo(f32, CV_32F);
                f32 += noise;
                f32.convertTo(frame, frame.depth());
            }
            return frame;
        };

        VideoOut out(o.out, size, fps, o.colour, o.quality);
        std::unique_ptr<VideoOut> clean;
        if (!o.clean.empty())
            clean = std::make_unique<VideoOut>(o.clean, size, fps, o.colour, o.quality);
        std::ofstream truth(o.truth);
        if (!truth) die("cannot open '" + o.truth + "' for writing");
        truth << "frame,pose_x,pose_y,pose_theta_deg,intended_x,intended_y,intended_theta_deg,"
                 "motion_dx,motion_dy,motion_dtheta_deg\n";

        double sx = 0, sy = 0, sa = 0;
        int written = 0;
        char line[512];
        for (int n = 0; n < frames; ++n) {
            if (video) {
                cv::Mat f;
                if (!cap.read(f) || f.empty()) break;
                plane = prepare(f);
            }
            out.write(record(n));
            if (clean) clean->write(renderer.render(plane, intended[n], intended[n], n));

            RigidTransform motion;
            if (n > 0) motion = synth::motion_between(poses[n - 1], poses[n]);
            std::snprintf(line, sizeof line, "%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", n,
                          poses[n].dx_px, poses[n].dy_px, disstab::deg_from_rad(poses[n].angle_rad),
                          intended[n].dx_px, intended[n].dy_px,
                          disstab::deg_from_rad(intended[n].angle_rad), motion.dx_px, motion.dy_px,
                          disstab::deg_from_rad(motion.angle_rad));
            truth << line;
            const RigidTransform shake = disstab::compose(poses[n], disstab::inverse(intended[n]));
            sx += shake.dx_px * shake.dx_px;
            sy += shake.dy_px * shake.dy_px;
            sa += shake.angle_rad * shake.angle_rad;
            ++written;
        }
        out.close();
        if (clean) clean->close();
        truth.close();
        if (!truth) die("error writing '" + o.truth + "'");
        if (written == 0) die("no frames written");
        const double rms_x = std::sqrt(sx / written), rms_y = std::sqrt(sy / written),
                     rms_deg = disstab::deg_from_rad(std::sqrt(sa / written));

        std::printf("disstab-shake: %d frames %dx%d @ %g fps, profile %s, %d object%s, source %s\n",
                    written, size.width, size.height, fps, o.profile.c_str(), n_objects,
                    n_objects == 1 ? "" : "s", o.synthetic ? "synthetic" : o.input.c_str());
        std::printf("  shake RMS (pose vs intended): x %.2f px, y %.2f px, %.3f deg\n", rms_x,
                    rms_y, rms_deg);
        char zoom_text[64];
        if (o.synthetic)
            std::snprintf(zoom_text, sizeof zoom_text, "synthetic scene, no zoom");
        else
            std::snprintf(zoom_text, sizeof zoom_text, "zoom %.1f%% over a cover fit", zoom_pct);
        std::printf(
            "  margin: %s, scene %dx%d for a %dx%d frame (%.0f,%.0f px each side, "
            "least spare %.1f px)%s\n",
            zoom_text, plane_size.width, plane_size.height, size.width, size.height, margin.x,
            margin.y, spare, spare < 0 ? " - BORDERS REPEAT" : "");
        std::printf("  -> %s, truth %s%s%s%s%s\n", o.out.c_str(), o.truth.c_str(),
                    clean ? ", clean " : "", clean ? o.clean.c_str() : "",
                    o.meta.empty() ? "" : ", meta ", o.meta.c_str());

        if (!o.meta.empty()) {
            std::ofstream meta(o.meta);
            if (!meta) die("cannot open '" + o.meta + "' for writing");
            char buf[2048];
            std::snprintf(
                buf, sizeof buf,
                "{\n  \"tool\": \"disstab-shake\",\n  \"profile\": \"%s\",\n  \"source\": \"%s\",\n"
                "  \"frames\": %d,\n  \"width\": %d,\n  \"height\": %d,\n  \"fps\": %.6g,\n"
                "  \"seed\": %llu,\n  \"objects\": %d,\n  \"colour\": %s,\n"
                "  \"jitter_px\": %.6g,\n  \"jitter_deg\": %.6g,\n  \"correlation_frames\": %.6g,\n"
                "  \"vibration_hz\": %.6g,\n  \"vibration_px\": [%.6g, %.6g],\n"
                "  \"vibration_deg\": %.6g,\n  \"pan_px_per_frame\": [%.6g, %.6g],\n"
                "  \"pan_start_frame\": %d,\n  \"sway_px\": %.6g,\n  \"sway_period_frames\": "
                "%.6g,\n"
                "  \"shake_rms_px\": [%.6g, %.6g],\n  \"shake_rms_deg\": %.6g,\n"
                "  \"contrast\": %.6g,\n  \"noise_grey\": %.6g,\n  \"shutter\": %.6g,\n"
                "  \"whip_start_frame\": %d,\n  \"whip_px_per_frame\": [%.6g, %.6g],\n"
                "  \"zoom_percent\": %.4g,\n  \"scene_size\": [%d, %d],\n"
                "  \"margin_px\": [%.1f, %.1f],\n  \"least_spare_px\": %.2f,\n"
                "  \"out\": \"%s\",\n  \"truth\": \"%s\",\n  \"clean\": \"%s\"\n}\n",
                o.profile.c_str(), o.synthetic ? "synthetic" : json_escape(o.input).c_str(),
                written, size.width, size.height, fps, static_cast<unsigned long long>(o.seed),
                n_objects, o.colour ? "true" : "false", profile.jitter_px, profile.jitter_deg,
                profile.correlation_frames, profile.vibration_hz, profile.vibration_px.x,
                profile.vibration_px.y, profile.vibration_deg, profile.pan_px_per_frame.x,
                profile.pan_px_per_frame.y, profile.pan_start_frame, profile.sway_px,
                profile.sway_period_frames, rms_x, rms_y, rms_deg, look.contrast, look.noise_grey,
                look.shutter, profile.whip_start_frame, profile.whip_px_per_frame.x,
                profile.whip_px_per_frame.y, zoom_pct, plane_size.width, plane_size.height,
                margin.x, margin.y, spare, json_escape(o.out).c_str(), json_escape(o.truth).c_str(),
                json_escape(o.clean).c_str());
            meta << buf;
            meta.close();
            if (!meta) die("error writing '" + o.meta + "'");
        }
    } catch (const std::exception& e) {
        die(e.what());
    }
    return 0;
}
