#include "metrics/truth.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace disstab::metrics {

namespace {

constexpr double kPi = 3.14159265358979323846;
double rad(double deg) {
    return deg * kPi / 180.0;
}
double deg(double r) {
    return r * 180.0 / kPi;
}

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return {};
    const auto e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ss(line);
    while (std::getline(ss, cell, ',')) cells.push_back(trim(cell));
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
}

// A CSV with a header: cells by column name.
class Table {
public:
    Table(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {
        std::string header;
        while (std::getline(in_, header)) {
            ++line_no_;
            if (!trim(header).empty()) break;
        }
        const auto names = split(header);
        for (std::size_t i = 0; i < names.size(); ++i) columns_[names[i]] = int(i);
        if (columns_.empty() || trim(header).empty())
            throw std::runtime_error(source_ + ": empty file (no header line)");
    }

    bool has(const std::string& name) const { return columns_.count(name) != 0; }

    void require(const std::vector<std::string>& names) const {
        for (const auto& n : names)
            if (!has(n))
                throw std::runtime_error(source_ + ": no column '" + n + "' in the header");
    }

    bool next() {
        std::string line;
        while (std::getline(in_, line)) {
            ++line_no_;
            if (trim(line).empty()) continue;
            cells_ = split(line);
            return true;
        }
        return false;
    }

    // The number in column `name`; NaN for an empty cell or a missing column
    // when `optional`.
    double number(const std::string& name, bool optional = false) const {
        const auto it = columns_.find(name);
        if (it == columns_.end()) {
            if (optional) return std::numeric_limits<double>::quiet_NaN();
            throw std::runtime_error(source_ + ": no column '" + name + "'");
        }
        const std::string cell =
            it->second < int(cells_.size()) ? cells_[it->second] : std::string();
        if (cell.empty()) {
            if (optional) return std::numeric_limits<double>::quiet_NaN();
            throw std::runtime_error(where() + ": empty '" + name + "'");
        }
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(cell.c_str(), &end);
        if (end == cell.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
            throw std::runtime_error(where() + ": '" + name + "' is not a number: '" + cell + "'");
        return v;
    }

    int integer(const std::string& name) const {
        const double v = number(name);
        if (v != std::floor(v) || v < 0 || v > 1e9)
            throw std::runtime_error(where() + ": '" + name + "' is not a frame number");
        return int(v);
    }

    std::string where() const { return source_ + ":" + std::to_string(line_no_); }

private:
    std::istream& in_;
    std::string source_;
    std::map<std::string, int> columns_;
    std::vector<std::string> cells_;
    int line_no_ = 0;
};

Pose pose_from(const Table& t, const char* x, const char* y, const char* theta_deg) {
    return {t.number(x), t.number(y), rad(t.number(theta_deg))};
}

}  // namespace

cv::Point2d pixel_centre(cv::Size size) {
    return {(size.width - 1) * 0.5, (size.height - 1) * 0.5};
}

cv::Matx33d pose_matrix(const Pose& pose, const cv::Point2d& c) {
    const double cs = std::cos(pose.theta_rad), sn = std::sin(pose.theta_rad);
    // q = R (p - c) + c + t = R p + (c - R c + t)
    return {cs, -sn, c.x - (cs * c.x - sn * c.y) + pose.x_px,
            sn, cs,  c.y - (sn * c.x + cs * c.y) + pose.y_px,
            0,  0,   1};
}

std::vector<TruthRow> read_truth_csv(std::istream& in, const std::string& source) {
    Table t(in, source);
    t.require({"frame", "pose_x", "pose_y", "pose_theta_deg", "intended_x", "intended_y",
               "intended_theta_deg", "motion_dx", "motion_dy", "motion_dtheta_deg"});
    std::vector<TruthRow> rows;
    while (t.next()) {
        TruthRow r;
        r.frame = t.integer("frame");
        r.pose = pose_from(t, "pose_x", "pose_y", "pose_theta_deg");
        r.intended = pose_from(t, "intended_x", "intended_y", "intended_theta_deg");
        r.motion = pose_from(t, "motion_dx", "motion_dy", "motion_dtheta_deg");
        if (r.frame != (rows.empty() ? 0 : rows.back().frame + 1))
            throw std::runtime_error(t.where() + ": frames must be numbered 0, 1, 2, ...");
        rows.push_back(r);
    }
    return rows;
}

std::vector<MotionRow> read_motion_csv(std::istream& in, const std::string& source) {
    Table t(in, source);
    t.require({"frame", "dx", "dy", "dtheta"});
    const bool corrections =
        t.has("correction-x") && t.has("correction-y") && t.has("correction-theta");
    std::vector<MotionRow> rows;
    while (t.next()) {
        MotionRow r;
        r.frame = t.integer("frame");
        r.motion = pose_from(t, "dx", "dy", "dtheta");
        if (corrections) {
            const double x = t.number("correction-x", true), y = t.number("correction-y", true),
                         a = t.number("correction-theta", true);
            r.has_correction = std::isfinite(x) && std::isfinite(y) && std::isfinite(a);
            if (r.has_correction) r.correction = {x, y, rad(a)};
        }
        rows.push_back(r);
    }
    return rows;
}

std::vector<TruthRow> read_truth_csv_file(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw std::runtime_error("cannot read truth CSV '" + path + "'");
    return read_truth_csv(f, path);
}

std::vector<MotionRow> read_motion_csv_file(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw std::runtime_error("cannot read motion CSV '" + path + "'");
    return read_motion_csv(f, path);
}

std::optional<EstimationError> estimation_error(const std::vector<TruthRow>& truth,
                                                const std::vector<MotionRow>& motion) {
    std::map<int, const TruthRow*> by_frame;
    int max_frame = -1;
    for (const auto& r : truth) {
        by_frame[r.frame] = &r;
        max_frame = std::max(max_frame, r.frame);
    }
    EstimationError e;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    e.per_frame_px.assign(std::size_t(max_frame + 1), nan);
    e.per_frame_deg.assign(std::size_t(max_frame + 1), nan);
    double ss_t = 0.0, ss_r = 0.0;
    for (const auto& m : motion) {
        if (m.frame == 0) continue;
        const auto it = by_frame.find(m.frame);
        if (it == by_frame.end()) continue;
        const Pose& t = it->second->motion;
        const double ex = m.motion.x_px - t.x_px, ey = m.motion.y_px - t.y_px;
        // Angles: the wrapped difference, in degrees.
        const double er = deg(std::remainder(m.motion.theta_rad - t.theta_rad, 2 * kPi));
        ss_t += ex * ex + ey * ey;
        ss_r += er * er;
        e.per_frame_px[m.frame] = std::hypot(ex, ey);
        e.per_frame_deg[m.frame] = std::abs(er);
        ++e.frames;
    }
    if (e.frames == 0) return std::nullopt;
    e.translation_rms_px = std::sqrt(ss_t / e.frames);
    e.rotation_rms_deg = std::sqrt(ss_r / e.frames);
    return e;
}

std::vector<cv::Matx33d> output_vs_intended(
    const std::vector<TruthRow>& truth,
    const std::vector<std::optional<cv::Matx33d>>& input_to_output, cv::Size frame_size) {
    const int count = int(input_to_output.size());
    if (count == 0 || int(truth.size()) < count) return {};
    // Fill the gaps: the nearest earlier matrix, the first one at the start.
    std::optional<cv::Matx33d> first;
    for (const auto& m : input_to_output)
        if (m) {
            first = m;
            break;
        }
    if (!first) return {};
    const cv::Point2d c = pixel_centre(frame_size);
    std::vector<cv::Matx33d> out;
    out.reserve(count);
    cv::Matx33d held = *first;
    for (int t = 0; t < count; ++t) {
        if (input_to_output[t]) held = *input_to_output[t];
        const cv::Matx33d d =
            held * pose_matrix(truth[t].pose, c) * pose_matrix(truth[t].intended, c).inv();
        out.push_back(d * (1.0 / d(2, 2)));
    }
    return out;
}

std::vector<std::optional<cv::Matx33d>> corrections_as_matrices(
    const std::vector<MotionRow>& motion, int count, cv::Size frame_size) {
    std::vector<std::optional<cv::Matx33d>> out(std::max(0, count));
    const cv::Point2d c = pixel_centre(frame_size);
    for (const auto& m : motion)
        if (m.has_correction && m.frame >= 0 && m.frame < count)
            out[m.frame] = pose_matrix(m.correction, c);
    return out;
}

}  // namespace disstab::metrics
