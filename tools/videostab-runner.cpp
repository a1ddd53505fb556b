// videostab-runner: OpenCV's own one-pass video stabilizer (the videostab
// module, Debian's libopencv-videostab) on a file, as a peer for the
// comparison in bench/compare. Single-threaded.
//
//   videostab-runner INPUT OUTPUT.avi [--radius 15] [--trim-ratio 0]
//                    [--model similarity] [--quality 95] [--quiet]
//
// The stabilizer: cv::videostab::OnePassStabilizer with
// KeypointBasedMotionEstimator over MotionEstimatorRansacL2 (the library's
// default estimator, here with MM_SIMILARITY unless --model), a
// GaussianMotionFilter of the same radius (it holds `radius` frames: the
// added latency), BORDER_REPLICATE, no deblurring, no inpainting. With the
// default trim ratio 0 the output has the input's size; a trim ratio r > 0
// crops r of the width and height on each side (OpenCV's postProcessFrame)
// and the output is that smaller size.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videostab.hpp>

namespace vs = cv::videostab;

namespace {

void usage(std::FILE* to) {
    std::fprintf(to,
                 "usage: videostab-runner INPUT OUTPUT.avi [options]\n"
                 "  --radius N        motion filter radius = frames held back   [15]\n"
                 "  --trim-ratio R    crop R of each side, 0..0.5 (output shrinks) [0]\n"
                 "  --model M         translation|translation-scale|rotation|rigid|\n"
                 "                    similarity|affine                          [similarity]\n"
                 "  --quality Q       MJPG quality 1..100                       [95]\n"
                 "  --quiet           print nothing but errors\n"
                 "OpenCV videostab OnePassStabilizer, KeypointBasedMotionEstimator over\n"
                 "MotionEstimatorRansacL2, GaussianMotionFilter(radius), BORDER_REPLICATE;\n"
                 "single-threaded (cv::setNumThreads(1)). Output: MJPG AVI.\n"
                 "Prints: frames, seconds, frames/s (reading, stabilizing and writing).\n");
}

[[noreturn]] void die(const std::string& text) {
    std::fprintf(stderr, "videostab-runner: %s\n", text.c_str());
    std::exit(2);
}

bool parse_model(const std::string& s, vs::MotionModel& m) {
    if (s == "translation")
        m = vs::MM_TRANSLATION;
    else if (s == "translation-scale")
        m = vs::MM_TRANSLATION_AND_SCALE;
    else if (s == "rotation")
        m = vs::MM_ROTATION;
    else if (s == "rigid")
        m = vs::MM_RIGID;
    else if (s == "similarity")
        m = vs::MM_SIMILARITY;
    else if (s == "affine")
        m = vs::MM_AFFINE;
    else
        return false;
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    std::string input, output, model_name = "similarity";
    int radius = 15, quality = 95;
    double trim = 0.0;
    bool quiet = false;
    int positional = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) die(a + " needs a value");
            return argv[++i];
        };
        if (a == "-h" || a == "--help") {
            usage(stdout);
            return 0;
        } else if (a == "--radius") {
            radius = std::atoi(next().c_str());
        } else if (a == "--trim-ratio") {
            trim = std::atof(next().c_str());
        } else if (a == "--model") {
            model_name = next();
        } else if (a == "--quality") {
            quality = std::atoi(next().c_str());
        } else if (a == "--quiet" || a == "-q") {
            quiet = true;
        } else if (a.size() > 1 && a[0] == '-') {
            usage(stderr);
            die("unknown option '" + a + "'");
        } else if (positional == 0) {
            input = a;
            ++positional;
        } else if (positional == 1) {
            output = a;
            ++positional;
        } else {
            die("too many arguments");
        }
    }
    if (input.empty() || output.empty()) {
        usage(stderr);
        return 2;
    }
    vs::MotionModel model;
    if (!parse_model(model_name, model)) die("unknown --model '" + model_name + "'");
    if (radius < 1 || radius > 500) die("--radius must be 1..500");
    if (!(trim >= 0.0 && trim < 0.5)) die("--trim-ratio must be in [0, 0.5)");
    if (quality < 1 || quality > 100) die("--quality must be 1..100");

    try {
        cv::setNumThreads(1);
        const auto t0 = std::chrono::steady_clock::now();
        cv::Ptr<vs::VideoFileSource> source = cv::makePtr<vs::VideoFileSource>(input);
        const double fps = source->fps() > 0 && source->fps() < 1000 ? source->fps() : 30.0;

        auto estimator = cv::makePtr<vs::KeypointBasedMotionEstimator>(
            cv::makePtr<vs::MotionEstimatorRansacL2>(model));
        vs::OnePassStabilizer stabilizer;
        stabilizer.setLog(cv::makePtr<vs::NullLog>());
        stabilizer.setFrameSource(source);
        stabilizer.setMotionEstimator(estimator);
        stabilizer.setRadius(radius);
        stabilizer.setMotionFilter(cv::makePtr<vs::GaussianMotionFilter>(radius));
        stabilizer.setTrimRatio(static_cast<float>(trim));
        stabilizer.setCorrectionForInclusion(false);
        stabilizer.setBorderMode(cv::BORDER_REPLICATE);

        cv::VideoWriter writer;
        long frames = 0;
        for (;;) {
            cv::Mat frame = stabilizer.nextFrame();
            if (frame.empty()) break;
            if (!writer.isOpened()) {
                writer.open(output, cv::CAP_OPENCV_MJPEG,
                            cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, frame.size(), true);
                if (!writer.isOpened()) die("cannot open '" + output + "' for writing (MJPG AVI)");
                writer.set(cv::VIDEOWRITER_PROP_QUALITY, quality);
            }
            writer.write(frame);
            ++frames;
        }
        writer.release();
        const double secs =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (frames == 0) die("no frames read from '" + input + "'");
        if (!quiet)
            std::printf(
                "videostab-runner: %ld frames in %.2f s (%.1f frames/s), radius %d, "
                "trim ratio %g, model %s -> %s\n",
                frames, secs, secs > 0 ? frames / secs : 0.0, radius, trim, model_name.c_str(),
                output.c_str());
    } catch (const std::exception& e) {
        die(e.what());
    }
    return 0;
}
