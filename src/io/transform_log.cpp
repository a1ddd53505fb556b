#include "io/transform_log.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "disstab/frame_result.hpp"

namespace disstab {

namespace {

const char* const kMagic = "# disstab transform v1";
const char* const kColumns =
    "pts_ns,frame,dx,dy,dtheta_deg,confidence,smoothed_x,smoothed_y,smoothed_theta_deg,"
    "raw_x,raw_y,raw_theta_deg,correction_x,correction_y,correction_theta_deg,zoom,analysed";
constexpr int kColumnCount = 17;

// %.17g: every double reads back to the same bits.
void put(std::ostream& o, double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    o << ',' << buf;
}

void put(std::ostream& o, const RigidTransform& t) {
    put(o, t.dx_px);
    put(o, t.dy_px);
    put(o, deg_from_rad(t.angle_rad));
}

bool parse_size(const std::string& line, cv::Size& size) {
    const std::size_t n = std::strlen(kMagic);
    if (line.compare(0, n, kMagic) != 0) return false;
    int w = 0, h = 0;
    if (std::sscanf(line.c_str() + n, " %dx%d", &w, &h) != 2 || w <= 0 || h <= 0) return false;
    size = {w, h};
    return true;
}

double to_double(const std::string& s, bool& ok) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    ok = ok && !s.empty() && end && *end == '\0' && errno == 0;
    return v;
}

std::int64_t to_int(const std::string& s, bool& ok) {
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    ok = ok && !s.empty() && end && *end == '\0' && errno == 0;
    return std::int64_t(v);
}

}  // namespace

RigidTransform normalised(const RigidTransform& t, cv::Size size) {
    return {t.dx_px / size.width, t.dy_px / size.height, t.angle_rad};
}

RigidTransform denormalised(const RigidTransform& t, cv::Size size) {
    return {t.dx_px * size.width, t.dy_px * size.height, t.angle_rad};
}

TransformWriter::TransformWriter(const std::string& path) : path_(path) {
    out_.open(path, std::ios::out | std::ios::trunc);
    if (!out_)
        throw TransformFileError(
            "cannot create transform file '" + path + "': " + std::strerror(errno), true);
}

void TransformWriter::write(const FrameResult& r) {
    if (r.size != size_ || !header_) {
        out_ << kMagic << ' ' << r.size.width << 'x' << r.size.height << '\n';
        if (!header_) out_ << kColumns << '\n';
        header_ = true;
        size_ = r.size;
    }
    if (r.size.width <= 0 || r.size.height <= 0) return;
    std::ostringstream line;
    line << r.pts_ns << ',' << r.index;
    put(line, normalised(r.estimate.motion, r.size));
    put(line, r.estimate.confidence);
    put(line, normalised(r.smoothed_path, r.size));
    put(line, normalised(r.raw_path, r.size));
    put(line, normalised(r.correction, r.size));
    put(line, r.zoom);
    line << ',' << (r.analysed ? 1 : 0) << '\n';
    out_ << line.str();
    out_.flush();
    if (!out_) throw TransformFileError("cannot write transform file '" + path_ + "'", true);
}

TransformLog TransformLog::read(const std::string& path) {
    std::ifstream in(path);
    if (!in)
        throw TransformFileError(
            "cannot open transform file '" + path + "': " + std::strerror(errno), false);
    TransformLog log;
    std::string line;
    int number = 0;
    bool magic = false, columns = false;
    auto bad = [&](const std::string& why) {
        return TransformFileError(
            "transform file '" + path + "' line " + std::to_string(number) + ": " + why, false);
    };
    while (std::getline(in, line)) {
        ++number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        if (line[0] == '#') {
            cv::Size size;
            if (parse_size(line, size)) {
                if (!magic) log.size_ = size;
                magic = true;
            }
            continue;
        }
        if (!magic)
            throw bad("not a disstab transform v1 file (no '# disstab transform v1 WxH' line)");
        if (!columns) {
            if (line.rfind("pts_ns,", 0) != 0) throw bad("no column header");
            columns = true;
            continue;
        }
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
        if (int(cells.size()) < kColumnCount)
            throw bad("expected " + std::to_string(kColumnCount) + " columns, found " +
                      std::to_string(cells.size()));
        bool ok = true;
        TransformRecord r;
        r.pts_ns = cells[0].empty() ? -1 : to_int(cells[0], ok);
        const std::int64_t frame = to_int(cells[1], ok);
        if (frame < 0) ok = false;
        r.frame = std::uint64_t(frame);
        std::vector<double> v;
        for (int i = 2; i < kColumnCount; ++i) v.push_back(to_double(cells[i], ok));
        if (!ok) throw bad("not a number");
        auto rigid = [&](int i) { return RigidTransform{v[i], v[i + 1], rad_from_deg(v[i + 2])}; };
        r.motion = rigid(0);
        r.confidence = v[3];
        r.smoothed = rigid(4);
        r.raw = rigid(7);
        r.correction = rigid(10);
        r.zoom = v[13] > 0 ? v[13] : 1.0;
        r.analysed = v[14] != 0.0;
        log.by_frame_.emplace(r.frame, log.records_.size());
        if (r.pts_ns >= 0) log.by_pts_.emplace(r.pts_ns, log.records_.size());
        log.records_.push_back(r);
    }
    if (!magic) throw bad("not a disstab transform v1 file (no '# disstab transform v1 WxH' line)");
    log.has_pts_ = !log.records_.empty() && log.by_pts_.size() == log.records_.size();
    return log;
}

const TransformRecord* TransformLog::find(std::uint64_t frame, std::int64_t pts_ns) const {
    if (has_pts_ && pts_ns >= 0) {
        const std::int64_t tolerance = 1000000;  // 1 ms
        auto it = by_pts_.lower_bound(pts_ns);
        const TransformRecord* best = nullptr;
        std::int64_t best_d = tolerance + 1;
        if (it != by_pts_.end() && it->first - pts_ns < best_d) {
            best_d = it->first - pts_ns;
            best = &records_[it->second];
        }
        if (it != by_pts_.begin()) {
            --it;
            if (pts_ns - it->first < best_d) best = &records_[it->second];
        }
        return best;
    }
    const auto it = by_frame_.find(frame);
    return it == by_frame_.end() ? nullptr : &records_[it->second];
}

}  // namespace disstab
