#include "metrics/path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace disstab::metrics {

namespace {

cv::Matx33d normalised(const cv::Matx33d& h) {
    const double w = h(2, 2);
    if (std::abs(w) < 1e-12) return h;
    return h * (1.0 / w);
}

double standard_deviation(const std::vector<double>& v) {
    if (v.empty()) return 0.0;
    double mean = 0.0;
    for (double x : v) mean += x;
    mean /= double(v.size());
    double ss = 0.0;
    for (double x : v) ss += (x - mean) * (x - mean);
    return std::sqrt(ss / double(v.size()));
}

using Track = std::vector<cv::Point2d>;

std::array<Track, 4> corner_tracks(const std::vector<cv::Matx33d>& path, cv::Size size) {
    const auto corners = frame_corners(size);
    std::array<Track, 4> tracks;
    for (int k = 0; k < 4; ++k) {
        tracks[k].reserve(path.size());
        for (const auto& p : path) tracks[k].push_back(map_point(p, corners[k]) - corners[k]);
    }
    return tracks;
}

// Centred moving average of +-radius samples at index i (caller keeps the
// window inside the track).
cv::Point2d window_mean(const Track& track, int i, int radius) {
    cv::Point2d s(0, 0);
    for (int j = i - radius; j <= i + radius; ++j) s += track[j];
    return s * (1.0 / (2 * radius + 1));
}

// Filtered displacement of every corner at every frame with a full window:
// high-pass (track minus moving average) or low-pass (the moving average).
std::optional<CornerRms> corner_rms(const std::vector<cv::Matx33d>& path, cv::Size size, int radius,
                                    bool high_pass, bool remove_mean) {
    const int n = int(path.size());
    if (n < 5 || radius < 1) return std::nullopt;
    if (n < 2 * radius + 1) radius = (n - 1) / 4;
    const auto tracks = corner_tracks(path, size);
    const int first = radius, last = n - 1 - radius;  // inclusive

    std::array<Track, 4> filtered;
    for (int k = 0; k < 4; ++k) {
        for (int i = first; i <= last; ++i) {
            const cv::Point2d avg = window_mean(tracks[k], i, radius);
            filtered[k].push_back(high_pass ? tracks[k][i] - avg : avg);
        }
        if (remove_mean) {
            cv::Point2d m(0, 0);
            for (const auto& d : filtered[k]) m += d;
            m *= 1.0 / double(filtered[k].size());
            for (auto& d : filtered[k]) d -= m;
        }
    }

    CornerRms out;
    out.per_frame_px.assign(n, std::numeric_limits<double>::quiet_NaN());
    double total = 0.0;
    for (int i = first; i <= last; ++i) {
        double frame_ss = 0.0;
        for (int k = 0; k < 4; ++k) {
            const cv::Point2d& d = filtered[k][i - first];
            frame_ss += d.dot(d);
        }
        out.per_frame_px[i] = std::sqrt(frame_ss / 4.0);
        total += frame_ss;
    }
    out.frames_used = last - first + 1;
    out.radius = radius;
    out.rms_px = std::sqrt(total / (4.0 * out.frames_used));
    return out;
}

}  // namespace

std::vector<cv::Matx33d> accumulate_path(const std::vector<cv::Matx33d>& inter_frame) {
    std::vector<cv::Matx33d> path;
    path.reserve(inter_frame.size() + 1);
    path.push_back(cv::Matx33d::eye());
    for (const auto& h : inter_frame) path.push_back(normalised(h * path.back()));
    return path;
}

std::optional<double> low_frequency_energy_ratio(const std::vector<double>& signal, int low_bins,
                                                 double still_std) {
    const int n = int(signal.size());
    if (low_bins < 1 || n < 2 * (low_bins + 1)) return std::nullopt;
    if (standard_deviation(signal) < still_std) return 1.0;

    cv::Mat in(1, n, CV_64F);
    for (int i = 0; i < n; ++i) in.at<double>(0, i) = signal[i];
    cv::Mat spectrum;
    cv::dft(in, spectrum, cv::DFT_COMPLEX_OUTPUT);
    double low = 0.0, total = 0.0;
    for (int k = 1; k <= n / 2; ++k) {
        const cv::Vec2d c = spectrum.at<cv::Vec2d>(0, k);
        const double e = c[0] * c[0] + c[1] * c[1];
        total += e;
        if (k <= low_bins) low += e;
    }
    if (!(total > 0.0)) return 1.0;  // constant signal: nothing but DC
    return low / total;
}

StillFloor still_floor(cv::Size size, double work_scale) {
    StillFloor f;
    const double scale = work_scale > 0.0 ? work_scale : 1.0;
    f.translation_px = kStillMotionPx / scale;
    const double half_diagonal = 0.5 * std::hypot(size.width, size.height);
    if (half_diagonal > 0.0) f.rotation_rad = f.translation_px / half_diagonal;
    return f;
}

std::optional<StabilityScore> stability_score(const std::vector<cv::Matx33d>& path, int low_bins,
                                              const StillFloor& floor) {
    std::vector<double> translation, rotation;
    translation.reserve(path.size());
    rotation.reserve(path.size());
    for (const auto& p0 : path) {
        const cv::Matx33d p = normalised(p0);
        translation.push_back(std::hypot(p(0, 2), p(1, 2)));
        rotation.push_back(std::atan2(p(1, 0), p(0, 0)));
    }
    const auto st = low_frequency_energy_ratio(translation, low_bins, floor.translation_px);
    const auto sr = low_frequency_energy_ratio(rotation, low_bins, floor.rotation_rad);
    if (!st || !sr) return std::nullopt;
    return StabilityScore{*st, *sr, 0.5 * (*st + *sr)};
}

std::array<cv::Point2d, 4> frame_corners(cv::Size size) {
    const double w = size.width - 1, h = size.height - 1;
    return {cv::Point2d(0, 0), cv::Point2d(w, 0), cv::Point2d(w, h), cv::Point2d(0, h)};
}

cv::Point2d map_point(const cv::Matx33d& h, const cv::Point2d& p) {
    const double x = h(0, 0) * p.x + h(0, 1) * p.y + h(0, 2);
    const double y = h(1, 0) * p.x + h(1, 1) * p.y + h(1, 2);
    const double w = h(2, 0) * p.x + h(2, 1) * p.y + h(2, 2);
    return {x / w, y / w};
}

std::optional<CornerRms> high_pass_corner_rms(const std::vector<cv::Matx33d>& path, cv::Size size,
                                              int radius) {
    return corner_rms(path, size, radius, true, false);
}

std::optional<CornerRms> low_pass_corner_rms(const std::vector<cv::Matx33d>& path, cv::Size size,
                                             int radius, bool remove_mean) {
    return corner_rms(path, size, radius, false, remove_mean);
}

CropDistortion crop_distortion(const cv::Matx33d& input_to_output) {
    const cv::Matx33d m = normalised(input_to_output);
    const cv::Matx22d a(m(0, 0), m(0, 1), m(1, 0), m(1, 1));
    CropDistortion out;
    out.scale = std::sqrt(std::abs(cv::determinant(a)));
    out.cropping = out.scale > 0.0 ? std::min(1.0, 1.0 / out.scale) : 0.0;
    cv::Matx21d sv;
    cv::SVD::compute(a, sv, cv::SVD::NO_UV);
    const double big = std::max(sv(0), sv(1)), small = std::min(sv(0), sv(1));
    out.distortion = big > 0.0 ? small / big : 0.0;
    return out;
}

}  // namespace disstab::metrics
