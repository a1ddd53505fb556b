#include "metrics/plan_score.hpp"

#include <algorithm>
#include <cmath>

#include "metrics/path.hpp"

namespace disstab::metrics {

double kept_fraction(const Pose& correction, cv::Size size) {
    // C(p) = R (p - c) + c + t, so C^-1(q) - c = R^T (q - c) - R^T t. With
    // q = c + s u (u: a frame corner relative to the centre), each source
    // coordinate is s v - b (v = R^T u, b = R^T t) and must stay within
    // +-half of the frame: one upper bound on s per corner and axis.
    const double hw = (size.width - 1) * 0.5, hh = (size.height - 1) * 0.5;
    const double cs = std::cos(correction.theta_rad), sn = std::sin(correction.theta_rad);
    const double bx = cs * correction.x_px + sn * correction.y_px;
    const double by = -sn * correction.x_px + cs * correction.y_px;
    double s = 1.0;
    auto bound = [&s](double v, double b, double half) {
        if (v > 0)
            s = std::min(s, (half + b) / v);
        else if (v < 0)
            s = std::min(s, (half - b) / -v);
        else if (std::abs(b) > half)
            s = 0.0;
    };
    for (const cv::Point2d u :
         {cv::Point2d(-hw, -hh), cv::Point2d(hw, -hh), cv::Point2d(hw, hh), cv::Point2d(-hw, hh)}) {
        bound(cs * u.x + sn * u.y, bx, hw);
        bound(-sn * u.x + cs * u.y, by, hh);
    }
    return std::max(0.0, s);
}

namespace {

// Per frame t = 1..n-2: RMS over the four corners of the second difference
// of their positions through maps[t-1], maps[t], maps[t+1].
std::vector<double> corner_acceleration(const std::vector<cv::Matx33d>& maps, cv::Size size) {
    const auto corners = frame_corners(size);
    std::vector<double> out;
    for (std::size_t t = 1; t + 1 < maps.size(); ++t) {
        double ss = 0.0;
        for (const auto& c : corners) {
            const cv::Point2d a =
                map_point(maps[t + 1], c) - 2.0 * map_point(maps[t], c) + map_point(maps[t - 1], c);
            ss += a.dot(a);
        }
        out.push_back(std::sqrt(ss / 4.0));
    }
    return out;
}

void rms_and_peak(const std::vector<double>& v, double& rms, double& peak) {
    double ss = 0.0;
    peak = 0.0;
    for (double x : v) {
        ss += x * x;
        peak = std::max(peak, x);
    }
    rms = v.empty() ? 0.0 : std::sqrt(ss / double(v.size()));
}

}  // namespace

std::optional<PlanScore> score_plan(const std::vector<TruthRow>& truth,
                                    const std::vector<Pose>& corrections, cv::Size size,
                                    int radius) {
    const int n = int(corrections.size());
    if (n < 5 || int(truth.size()) != n) return std::nullopt;
    const cv::Point2d c = pixel_centre(size);
    std::vector<std::optional<cv::Matx33d>> to_output(n);
    std::vector<cv::Matx33d> shown(n), input(n);
    PlanScore sc;
    sc.frames = n;
    sc.crop = 1.0;
    double kept_sum = 0.0;
    for (int t = 0; t < n; ++t) {
        const cv::Matx33d m = pose_matrix(corrections[t], c);
        to_output[t] = m;
        input[t] = pose_matrix(truth[t].pose, c);
        shown[t] = m * input[t];
        const double k = kept_fraction(corrections[t], size);
        sc.crop = std::min(sc.crop, k);
        kept_sum += k;
    }
    sc.crop_mean = kept_sum / n;
    const std::vector<cv::Matx33d> d = output_vs_intended(truth, to_output, size);
    const auto jitter = high_pass_corner_rms(d, size, radius);
    const auto follow = low_pass_corner_rms(d, size, radius, true);
    if (!jitter || !follow) return std::nullopt;
    sc.true_jitter_px = jitter->rms_px;
    sc.follow_error_px = follow->rms_px;
    for (double v : follow->per_frame_px)
        if (std::isfinite(v)) sc.follow_peak_px = std::max(sc.follow_peak_px, v);
    rms_and_peak(corner_acceleration(shown, size), sc.accel_rms_px, sc.accel_peak_px);
    rms_and_peak(corner_acceleration(input, size), sc.input_accel_rms_px, sc.input_accel_peak_px);
    return sc;
}

}  // namespace disstab::metrics
