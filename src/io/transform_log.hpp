// The transform file (docs/transform-format.md): one CSV line per output
// frame with the estimated motion, the camera paths and the applied
// correction, normalised by the frame size so that a file written at one
// resolution applies at another.
#pragma once

#include <cstdint>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/frame_result.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab {

/// A transform file that cannot be opened, written or parsed.
class TransformFileError : public std::runtime_error {
public:
    TransformFileError(const std::string& what, bool writing)
        : std::runtime_error(what), writing_(writing) {}
    bool writing() const { return writing_; }

private:
    bool writing_;
};

/// Translations divided by the frame width (x) and height (y); angles as
/// they are. Exact at any size with the same aspect ratio (a rotation about
/// the centre scales uniformly); approximate when the aspect ratio changes.
RigidTransform normalised(const RigidTransform& t, cv::Size size);
RigidTransform denormalised(const RigidTransform& t, cv::Size size);

/// One line of the file, normalised.
struct TransformRecord {
    std::int64_t pts_ns = -1;  ///< -1: the frame had no timestamp
    std::uint64_t frame = 0;
    RigidTransform motion;
    double confidence = 0.0;
    RigidTransform smoothed, raw, correction;
    double zoom = 1.0;
    bool analysed = false;
};

/// Writes one record per frame; the header goes out with the first frame
/// (its size), and a new `# disstab transform v1 WxH` line whenever the
/// frame size changes. Every line is flushed, so a crashed pipeline leaves
/// a readable file.
class TransformWriter {
public:
    /// Throws TransformFileError when the file cannot be created.
    explicit TransformWriter(const std::string& path);
    void write(const FrameResult& result);

private:
    std::string path_;  ///< for the error message
    std::ofstream out_;
    cv::Size size_;
    bool header_ = false;
};

/// A whole file, read up front (a transform file is ~200 bytes a frame).
class TransformLog {
public:
    /// Throws TransformFileError when the file cannot be read, or is not a
    /// disstab transform v1 file, or a line cannot be parsed.
    static TransformLog read(const std::string& path);

    /// The record for a frame: by PTS when the file has timestamps and
    /// pts_ns >= 0 (the record within +-1 ms, nearest first), by frame index
    /// otherwise. nullptr when there is none.
    const TransformRecord* find(std::uint64_t frame, std::int64_t pts_ns) const;

    const std::vector<TransformRecord>& records() const { return records_; }
    cv::Size size() const { return size_; }  ///< the first size declared
    bool has_pts() const { return has_pts_; }

private:
    std::vector<TransformRecord> records_;
    std::map<std::int64_t, std::size_t> by_pts_;
    std::map<std::uint64_t, std::size_t> by_frame_;
    cv::Size size_;
    bool has_pts_ = false;
};

}  // namespace disstab
