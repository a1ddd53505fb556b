// The file-reading path of disstab-metrics: videos through cv::VideoCapture
// (any container/codec OpenCV's backends read), CSVs from disk.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

#include "metrics/analyser.hpp"

namespace disstab::metrics {

/// A file that does not exist, cannot be opened or decoded, or a CSV that
/// cannot be parsed.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct VideoJob {
    std::string output;  ///< required: the stabilized video
    std::string input;   ///< the unstabilized video, frame-aligned with output
    std::string clean;   ///< an unshaken render at the intended poses
    std::string truth;   ///< disstab-make-sample truth CSV
    std::string motion;  ///< disstab-demo motion CSV
    int max_frames = 0;  ///< 0: all frames
    /// The output video is disstab-demo's side-by-side comparison: input on
    /// the left half, stabilized on the right half. The right half is the
    /// output; the left half is the input unless `input` is given.
    bool side_by_side = false;
    AnalyserOptions options;
    std::function<void(int frames)> progress;  ///< called every 25 frames
};

/// Read everything and compute the report. Throws InputError for unreadable
/// or malformed inputs.
Report analyse_files(const VideoJob& job);

}  // namespace disstab::metrics
