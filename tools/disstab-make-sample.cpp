// disstab-make-sample: writes the built-in shaky sample clip (an MJPG AVI)
// and its ground truth (CSV), from the synthetic scene of the core library.
// No GStreamer, no footage from outside the project.
//
//   disstab-make-sample [--out shaky.avi] [--truth truth.csv] [--frames 300]
//                       [--size 640x480] [--fps 30] [--seed 1] [--grey]
//                       [--jitter-px 5] [--jitter-deg 0.6] [--pan-px 0.5]
//                       [--objects 2] [--quality 90]

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "disstab/rigid_transform.hpp"
#include "synthetic/synthetic_scene.hpp"

namespace {

struct Options {
    std::string out = "shaky.avi";
    std::string truth = "truth.csv";
    int frames = 300;
    cv::Size size{640, 480};
    double fps = 30.0;
    std::uint64_t seed = 1;
    bool colour = true;
    double jitter_px = 5.0;
    double jitter_deg = 0.6;
    double correlation_frames = 2.0;
    double pan_px = 0.5;
    int objects = 2;
    int quality = 90;
};

void usage(std::FILE* to) {
    std::fprintf(to,
                 "usage: disstab-make-sample [options]\n"
                 "  --out FILE          clip to write (MJPG AVI)       [shaky.avi]\n"
                 "  --truth FILE        ground truth CSV to write      [truth.csv]\n"
                 "  --frames N          number of frames               [300]\n"
                 "  --size WxH          frame size                     [640x480]\n"
                 "  --fps F             frame rate                     [30]\n"
                 "  --seed N            scene, shake and object seed   [1]\n"
                 "  --grey              greyscale scene (default colour)\n"
                 "  --jitter-px X       RMS translation jitter, px     [5]\n"
                 "  --jitter-deg X      RMS rotation jitter, degrees   [0.6]\n"
                 "  --correlation X     jitter time constant, frames   [2]\n"
                 "  --pan-px X          horizontal pan, px per frame   [0.5]\n"
                 "  --objects N         moving objects, 0..2           [2]\n"
                 "  --quality Q         JPEG quality 1..100            [90]\n"
                 "truth.csv columns: frame,pose_x,pose_y,pose_theta_deg,intended_x,\n"
                 "intended_y,intended_theta_deg,motion_dx,motion_dy,motion_dtheta_deg\n"
                 "(motion: from the previous frame to this one, image content, about the\n"
                 "frame centre; zero for frame 0).\n");
}

[[noreturn]] void die(const std::string& text) {
    std::fprintf(stderr, "disstab-make-sample: %s\n", text.c_str());
    std::exit(2);
}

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
        long long i = std::stoll(v, &used, 0);
        if (used != v.size()) throw std::invalid_argument(v);
        return i;
    } catch (const std::exception&) {
        die(opt + ": not an integer: '" + v + "'");
    }
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        std::string value;
        // Accept both "--opt value" and "--opt=value".
        auto eq = a.find('=');
        bool has_inline = a.rfind("--", 0) == 0 && eq != std::string::npos;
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
        } else if (a == "--out" || a == "-o") {
            o.out = next();
        } else if (a == "--truth") {
            o.truth = next();
        } else if (a == "--frames" || a == "-n") {
            o.frames = static_cast<int>(to_int(a, next()));
        } else if (a == "--size") {
            std::string v = next();
            int w = 0, h = 0;
            char x = 0, extra = 0;
            if (std::sscanf(v.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 ||
                (x != 'x' && x != 'X'))
                die("--size: expected WxH, got '" + v + "'");
            o.size = {w, h};
        } else if (a == "--fps") {
            o.fps = to_double(a, next());
        } else if (a == "--seed") {
            o.seed = static_cast<std::uint64_t>(to_int(a, next()));
        } else if (a == "--grey" || a == "--gray") {
            o.colour = false;
        } else if (a == "--jitter-px") {
            o.jitter_px = to_double(a, next());
        } else if (a == "--jitter-deg") {
            o.jitter_deg = to_double(a, next());
        } else if (a == "--correlation") {
            o.correlation_frames = to_double(a, next());
        } else if (a == "--pan-px") {
            o.pan_px = to_double(a, next());
        } else if (a == "--objects") {
            o.objects = static_cast<int>(to_int(a, next()));
        } else if (a == "--quality") {
            o.quality = static_cast<int>(to_int(a, next()));
        } else {
            usage(stderr);
            die("unknown argument '" + a + "'");
        }
    }
    if (o.frames < 1) die("--frames must be at least 1");
    // Even sizes: I420 and x264 downstream want them.
    if (o.size.width < 64 || o.size.height < 48 || o.size.width % 2 || o.size.height % 2)
        die("--size must be even and at least 64x48");
    if (!(o.fps > 0.0)) die("--fps must be positive");
    if (o.objects < 0 || o.objects > 2) die("--objects must be 0, 1 or 2");
    if (o.quality < 1 || o.quality > 100) die("--quality must be 1..100");
    if (o.jitter_px < 0 || o.jitter_deg < 0 || o.correlation_frames < 0)
        die("jitter options must not be negative");
    return o;
}

// Objects in frame coordinates, sized relative to the frame so that other
// sizes keep the same proportions: a large textured rectangle (~7% of the
// frame) crossing left to right, and a smaller one (~2%) going the other way.
std::vector<disstab::synth::MovingObject> make_objects(const Options& o) {
    const double w = o.size.width, h = o.size.height;
    // Both cross most of the frame over the clip, whatever its length.
    const double span = std::max(o.frames - 1, 1);
    std::vector<disstab::synth::MovingObject> objects;
    if (o.objects >= 1) {
        disstab::synth::MovingObject big;
        big.rect_px = cv::Rect2d(0.04 * w, 0.52 * h, 0.275 * w, 0.27 * h);
        big.velocity_px = cv::Point2d(0.62 * w / span, -0.12 * h / span);
        big.texture_seed = o.seed * 1000 + 11;
        objects.push_back(big);
    }
    if (o.objects >= 2) {
        disstab::synth::MovingObject small;
        small.rect_px = cv::Rect2d(0.78 * w, 0.10 * h, 0.15 * w, 0.15 * h);
        small.velocity_px = cv::Point2d(-0.55 * w / span, 0.25 * h / span);
        small.texture_seed = o.seed * 1000 + 23;
        objects.push_back(small);
    }
    return objects;
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse(argc, argv);
    try {
        namespace synth = disstab::synth;
        synth::SyntheticScene scene(o.size, o.seed, o.colour);
        for (const auto& object : make_objects(o)) scene.add_object(object);

        synth::ShakeProfile profile;
        profile.jitter_px = o.jitter_px;
        profile.jitter_deg = o.jitter_deg;
        profile.correlation_frames = o.correlation_frames;
        profile.pan_px_per_frame = cv::Point2d(o.pan_px, 0.0);
        profile.seed = o.seed * 7919 + 7;
        const std::vector<disstab::RigidTransform> poses = synth::camera_path(profile, o.frames);
        const std::vector<disstab::RigidTransform> intended =
            synth::intended_path(profile, o.frames);
        if (static_cast<int>(poses.size()) != o.frames ||
            static_cast<int>(intended.size()) != o.frames)
            die("camera_path/intended_path returned the wrong number of poses");

        // OpenCV's own MJPEG writer: always built into videoio, no FFmpeg
        // backend needed, and it honours the quality setting.
        cv::VideoWriter writer;
        const std::vector<int> params{cv::VIDEOWRITER_PROP_IS_COLOR, o.colour ? 1 : 0};
        writer.open(o.out, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), o.fps,
                    o.size, params);
        if (!writer.isOpened()) die("cannot open '" + o.out + "' for writing (MJPG AVI)");
        // The MJPEG backend takes the quality through set(), not open()'s params.
        writer.set(cv::VIDEOWRITER_PROP_QUALITY, o.quality);

        std::ofstream truth(o.truth);
        if (!truth) die("cannot open '" + o.truth + "' for writing");
        truth << "frame,pose_x,pose_y,pose_theta_deg,intended_x,intended_y,intended_theta_deg,"
                 "motion_dx,motion_dy,motion_dtheta_deg\n";

        double coverage_sum = 0.0;
        char line[512];
        for (int n = 0; n < o.frames; ++n) {
            cv::Mat frame = scene.render(poses[n], n);
            if (frame.size() != o.size) die("render() returned a frame of the wrong size");
            writer.write(frame);
            coverage_sum += scene.object_coverage(n);

            disstab::RigidTransform motion;
            if (n > 0) motion = synth::motion_between(poses[n - 1], poses[n]);
            std::snprintf(line, sizeof line, "%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", n,
                          poses[n].dx_px, poses[n].dy_px, disstab::deg_from_rad(poses[n].angle_rad),
                          intended[n].dx_px, intended[n].dy_px,
                          disstab::deg_from_rad(intended[n].angle_rad), motion.dx_px, motion.dy_px,
                          disstab::deg_from_rad(motion.angle_rad));
            truth << line;
        }
        writer.release();
        truth.close();
        if (!truth) die("error writing '" + o.truth + "'");

        std::printf(
            "disstab-make-sample: %d frames %dx%d @ %g fps (%s, %d moving object%s, "
            "mean coverage %.1f%%) -> %s, truth -> %s\n",
            o.frames, o.size.width, o.size.height, o.fps, o.colour ? "colour" : "grey", o.objects,
            o.objects == 1 ? "" : "s", 100.0 * coverage_sum / o.frames, o.out.c_str(),
            o.truth.c_str());
    } catch (const std::exception& e) {
        die(e.what());
    }
    return 0;
}
