#include "metrics/video.hpp"

#include <fstream>
#include <memory>

#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

namespace disstab::metrics {

namespace {

// A video opened and checked for a first decodable frame.
class Reader {
public:
    Reader(const std::string& path, const char* role) {
        if (!std::ifstream(path).good())
            throw InputError(std::string(role) + " video '" + path +
                             "': no such file or not readable");
        // FFmpeg reads every common container and fails quietly; OpenCV's
        // own MJPEG reader is the fallback. Other backends (GStreamer) only
        // when OpenCV has no FFmpeg: they report a bad file noisily.
        if (cv::videoio_registry::hasBackend(cv::CAP_FFMPEG)) {
            cap_.open(path, cv::CAP_FFMPEG);
            if (!cap_.isOpened()) cap_.open(path, cv::CAP_OPENCV_MJPEG);
        } else {
            cap_.open(path, cv::CAP_ANY);
        }
        if (!cap_.isOpened())
            throw InputError(std::string(role) + " video '" + path +
                             "': cannot be opened (unsupported container or codec?)");
        if (!cap_.read(first_) || first_.empty())
            throw InputError(std::string(role) + " video '" + path + "': no decodable frame");
    }

    // The next frame; empty at the end.
    cv::Mat next() {
        if (!first_.empty()) {
            cv::Mat f = first_;
            first_.release();
            return f;
        }
        cv::Mat f;
        if (!cap_.read(f)) return {};
        return f;
    }

private:
    cv::VideoCapture cap_;
    cv::Mat first_;
};

}  // namespace

Report analyse_files(const VideoJob& job) {
    if (job.output.empty()) throw InputError("no output video given");
    // CSVs first: fail before the slow part.
    std::vector<TruthRow> truth;
    std::vector<MotionRow> motion;
    try {
        if (!job.truth.empty()) truth = read_truth_csv_file(job.truth);
        if (!job.motion.empty()) motion = read_motion_csv_file(job.motion);
    } catch (const std::runtime_error& e) {
        throw InputError(e.what());
    }

    Reader output(job.output, "output");
    std::unique_ptr<Reader> input, clean;
    if (!job.input.empty()) input = std::make_unique<Reader>(job.input, "input");
    if (!job.clean.empty()) clean = std::make_unique<Reader>(job.clean, "clean");

    Analyser analyser(job.options);
    bool input_ended = false, clean_ended = false;
    for (;;) {
        if (job.max_frames > 0 && analyser.frames() >= job.max_frames) break;
        cv::Mat out = output.next();
        if (out.empty()) break;
        cv::Mat in, cl;
        if (job.side_by_side) {
            if (out.cols < 2 * 16)
                throw InputError("output video '" + job.output +
                                 "': too narrow for --side-by-side");
            const int half = out.cols / 2;
            if (!input) in = out(cv::Rect(0, 0, half, out.rows)).clone();
            out = out(cv::Rect(out.cols - half, 0, half, out.rows)).clone();
        }
        if (input && !input_ended) {
            in = input->next();
            input_ended = in.empty();
        }
        if (clean && !clean_ended) {
            cl = clean->next();
            clean_ended = cl.empty();
        }
        try {
            analyser.push(out, in, cl);
        } catch (const std::invalid_argument& e) {
            throw InputError(std::string("frame ") + std::to_string(analyser.frames()) + ": " +
                             e.what());
        }
        if (job.progress && analyser.frames() % 25 == 0) job.progress(analyser.frames());
    }
    return analyser.finish(job.truth.empty() ? nullptr : &truth,
                           job.motion.empty() ? nullptr : &motion);
}

}  // namespace disstab::metrics
