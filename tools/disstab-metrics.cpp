// disstab-metrics: the standard stabilization quality metrics of a
// stabilized video (stability score, cropping ratio, distortion, ITF,
// residual jitter) and, with the synthetic generator's ground truth, the true
// residual jitter, the follow error and the motion estimation error.
// Prints one JSON object on stdout; see docs/metrics.md.
//
//   disstab-metrics --output OUT.mp4 [--input IN.mp4] [--truth T.csv]
//                   [--motion M.csv] [--clean C.avi] [--csv per-frame.csv]
//                   [--max-frames N] [--work-width 640] [--detector sift|orb]
//                   [--max-features 1000] [--itf-crop 0.8] [--jitter-radius 15]
//                   [--side-by-side] [--quiet]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>

#include <unistd.h>

#include <opencv2/core/utils/logger.hpp>

#include "metrics/report.hpp"
#include "metrics/video.hpp"

namespace {

namespace m = disstab::metrics;

void usage(std::FILE* to) {
    std::fprintf(
        to,
        "usage: disstab-metrics --output OUT [options]\n"
        "  --output FILE        the stabilized video (required)\n"
        "  --input FILE         the unstabilized video: cropping, distortion, itf_gain\n"
        "  --truth FILE         ground truth CSV of disstab-make-sample\n"
        "  --motion FILE        motion CSV of disstab-demo (dx, dy, dtheta, correction-*)\n"
        "  --clean FILE         unshaken render of the scene at the intended poses\n"
        "  --csv FILE           write per-frame values here\n"
        "  --max-frames N       analyse at most N frames                 [all]\n"
        "  --work-width N       feature detection width, px             [640]\n"
        "  --detector NAME      sift or orb                              [sift]\n"
        "  --max-features N     keypoints per frame (0: all, sift only)  [1000]\n"
        "  --itf-crop F         share of width and height used by ITF    [0.8]\n"
        "  --jitter-radius N    moving-average half window, frames       [15]\n"
        "  --side-by-side       OUT is disstab-demo's comparison video: the right half\n"
        "                       is the output, the left half the input (unless --input)\n"
        "  --quiet              no progress on stderr\n"
        "Prints one JSON object on stdout (null for metrics that cannot be computed).\n"
        "Exit status: 0 success, 2 bad arguments or unreadable input, 1 other errors.\n"
        "Definitions: docs/metrics.md.\n");
}

[[noreturn]] void die(const std::string& text, int status = 2) {
    std::fprintf(stderr, "disstab-metrics: %s\n", text.c_str());
    std::exit(status);
}

double to_double(const std::string& opt, const std::string& v) {
    try {
        std::size_t used = 0;
        const double d = std::stod(v, &used);
        if (used != v.size() || !std::isfinite(d)) throw std::invalid_argument(v);
        return d;
    } catch (const std::exception&) {
        die(opt + ": not a number: '" + v + "'");
    }
}

int to_int(const std::string& opt, const std::string& v) {
    try {
        std::size_t used = 0;
        const long long i = std::stoll(v, &used, 10);
        if (used != v.size() || i < 0 || i > 1000000000LL) throw std::invalid_argument(v);
        return int(i);
    } catch (const std::exception&) {
        die(opt + ": not a non-negative integer: '" + v + "'");
    }
}

struct Cli {
    m::VideoJob job;
    std::string csv;
    bool quiet = false;
};

Cli parse(int argc, char** argv) {
    Cli c;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i], value;
        const auto eq = a.find('=');
        const bool inline_value = a.rfind("--", 0) == 0 && eq != std::string::npos;
        if (inline_value) {
            value = a.substr(eq + 1);
            a = a.substr(0, eq);
        }
        auto next = [&]() -> std::string {
            if (inline_value) return value;
            if (i + 1 >= argc) die(a + " needs a value");
            return argv[++i];
        };
        if (a == "-h" || a == "--help") {
            usage(stdout);
            std::exit(0);
        } else if (a == "--output" || a == "-o") {
            c.job.output = next();
        } else if (a == "--input" || a == "-i") {
            c.job.input = next();
        } else if (a == "--truth") {
            c.job.truth = next();
        } else if (a == "--motion") {
            c.job.motion = next();
        } else if (a == "--clean") {
            c.job.clean = next();
        } else if (a == "--csv") {
            c.csv = next();
        } else if (a == "--max-frames") {
            c.job.max_frames = to_int(a, next());
        } else if (a == "--work-width") {
            c.job.options.features.work_width = to_int(a, next());
            if (c.job.options.features.work_width < 32) die("--work-width must be at least 32");
        } else if (a == "--detector") {
            try {
                c.job.options.features.detector = m::parse_detector(next());
            } catch (const std::exception& e) {
                die(std::string("--detector: ") + e.what());
            }
        } else if (a == "--max-features") {
            c.job.options.features.max_features = to_int(a, next());
        } else if (a == "--itf-crop") {
            c.job.options.itf_centre_fraction = to_double(a, next());
            if (!(c.job.options.itf_centre_fraction > 0 && c.job.options.itf_centre_fraction <= 1))
                die("--itf-crop must be in (0, 1]");
        } else if (a == "--jitter-radius") {
            c.job.options.jitter_radius = to_int(a, next());
            if (c.job.options.jitter_radius < 1) die("--jitter-radius must be at least 1");
        } else if (a == "--side-by-side") {
            c.job.side_by_side = true;
        } else if (a == "--quiet" || a == "-q") {
            c.quiet = true;
        } else {
            usage(stderr);
            die("unknown argument '" + a + "'");
        }
    }
    if (c.job.output.empty()) {
        usage(stderr);
        die("--output is required");
    }
    return c;
}

}  // namespace

int main(int argc, char** argv) {
    Cli cli = parse(argc, argv);
    // Backend chatter ("[ WARN ] ... GStreamer warning") would drown our own messages.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    if (!cli.quiet && isatty(fileno(stderr)))
        cli.job.progress = [](int n) { std::fprintf(stderr, "disstab-metrics: %d frames\r", n); };

    const auto start = std::chrono::steady_clock::now();
    m::Report report;
    try {
        report = m::analyse_files(cli.job);
    } catch (const m::InputError& e) {
        die(e.what(), 2);
    } catch (const std::exception& e) {
        die(e.what(), 1);
    }
    if (cli.job.progress) std::fprintf(stderr, "\n");

    if (!cli.csv.empty()) {
        std::ofstream f(cli.csv);
        if (!f) die("cannot write CSV '" + cli.csv + "'", 1);
        m::write_csv(report, f);
        f.close();
        if (!f) die("error writing CSV '" + cli.csv + "'", 1);
    }

    m::RunInfo info;
    info.output = cli.job.output;
    info.input = cli.job.input;
    info.clean = cli.job.clean;
    info.truth = cli.job.truth;
    info.motion = cli.job.motion;
    info.side_by_side = cli.job.side_by_side;
    info.elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fputs(m::to_json(report, info).c_str(), stdout);
    return std::fflush(stdout) == 0 ? 0 : 1;
}
