#include "metrics/report.hpp"

#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>

namespace disstab::metrics {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string number(const std::optional<double>& v) {
    return v ? number(*v) : "null";
}

std::string quoted(const std::string& s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        switch (c) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\t':
                out += "\\t";
                break;
            case '\r':
                out += "\\r";
                break;
            default:
                if (c < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else {
                    out += char(c);
                }
        }
    }
    return out + "\"";
}

std::string path_or_null(const std::string& s) {
    return s.empty() ? "null" : quoted(s);
}

std::string size_or_null(cv::Size s) {
    if (s.empty()) return "null";
    return "[" + std::to_string(s.width) + ", " + std::to_string(s.height) + "]";
}

// Collects "key": value lines of one object.
class Object {
public:
    explicit Object(int indent) : indent_(indent) {}
    Object& add(const std::string& key, const std::string& raw_value) {
        items_.push_back(std::string(indent_ + 2, ' ') + quoted(key) + ": " + raw_value);
        return *this;
    }
    std::string str() const {
        std::string s = "{\n";
        for (std::size_t i = 0; i < items_.size(); ++i)
            s += items_[i] + (i + 1 < items_.size() ? ",\n" : "\n");
        return s + std::string(indent_, ' ') + "}";
    }

private:
    int indent_;
    std::vector<std::string> items_;
};

std::string cell(double v, const char* fmt = "%.6g") {
    if (!std::isfinite(v)) return "";
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

double at(const std::vector<double>& v, int i) {
    return i >= 0 && i < int(v.size()) ? v[i] : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::string to_json(const Report& r, const RunInfo& info) {
    Object o(0);
    o.add("tool", quoted("disstab-metrics"));
    o.add("output", path_or_null(info.output));
    o.add("input", path_or_null(info.input));
    o.add("clean", path_or_null(info.clean));
    o.add("truth", path_or_null(info.truth));
    o.add("motion", path_or_null(info.motion));
    o.add("side_by_side", info.side_by_side ? "true" : "false");
    o.add("frames", std::to_string(r.frames));
    o.add("input_frames", std::to_string(r.input_frames));
    o.add("clean_frames", std::to_string(r.clean_frames));
    o.add("output_size", size_or_null(r.output_size));
    o.add("input_size", size_or_null(r.input_size));
    o.add("detector", quoted(detector_name(r.options.features.detector)));
    o.add("work_width", std::to_string(r.options.features.work_width));
    o.add("itf_centre_fraction", number(r.options.itf_centre_fraction));
    o.add("jitter_radius_frames", std::to_string(r.options.jitter_radius));

    if (r.stability) {
        Object s(2);
        s.add("translation", number(r.stability->translation));
        s.add("rotation", number(r.stability->rotation));
        s.add("mean", number(r.stability->mean));
        o.add("stability", s.str());
    } else {
        o.add("stability", "null");
    }
    if (r.cropping_mean) {
        Object c(2);
        c.add("mean", number(r.cropping_mean)).add("min", number(r.cropping_min));
        o.add("cropping", c.str());
        Object d(2);
        d.add("mean", number(r.distortion_mean)).add("min", number(r.distortion_min));
        o.add("distortion", d.str());
    } else {
        o.add("cropping", "null");
        o.add("distortion", "null");
    }
    o.add("itf", number(r.itf_db));
    o.add("itf_input", number(r.itf_input_db));
    o.add("itf_gain", number(r.itf_gain_db));
    if (r.black_border_mean) {
        Object b(2);
        b.add("mean", number(r.black_border_mean)).add("max", number(r.black_border_max));
        b.add("frames", number(r.black_border_frames));
        o.add("black_border", b.str());
    } else {
        o.add("black_border", "null");
    }
    o.add("residual_jitter_px", number(r.residual_jitter_px));
    o.add("true_residual_jitter_px", number(r.true_residual_jitter_px));
    o.add("follow_error_px", number(r.follow_error_px));
    o.add("truth_source",
          r.truth_source == TruthSource::None ? "null" : quoted(truth_source_name(r.truth_source)));
    if (r.estimation) {
        Object e(2);
        e.add("translation_rms_px", number(r.estimation->translation_rms_px));
        e.add("rotation_rms_deg", number(r.estimation->rotation_rms_deg));
        e.add("frames", std::to_string(r.estimation->frames));
        o.add("estimation_error", e.str());
    } else {
        o.add("estimation_error", "null");
    }
    Object f(2);
    f.add("inter_frame", std::to_string(r.inter_frame_failures));
    f.add("input_output", std::to_string(r.input_output_failures));
    f.add("clean", std::to_string(r.clean_failures));
    o.add("failures", f.str());
    std::string notes = "[";
    for (std::size_t i = 0; i < r.notes.size(); ++i) notes += (i ? ", " : "") + quoted(r.notes[i]);
    o.add("notes", notes + "]");
    o.add("elapsed_s", number(info.elapsed_s));
    return o.str() + "\n";
}

void write_csv(const Report& r, std::ostream& out) {
    out << "frame,inter_ok,inter_inliers,inter_dx,inter_dy,inter_rot_deg,path_x,path_y,"
           "path_rot_deg,residual_jitter_px,psnr_db,psnr_input_db,io_ok,scale,cropping,"
           "distortion,clean_ok,true_jitter_px,follow_error_px,estimation_error_px,"
           "estimation_error_deg,black_border\n";
    for (int t = 0; t < r.frames; ++t) {
        const FrameRecord& f = r.per_frame[t];
        std::ostringstream row;
        row << t << ',';
        if (t > 0) {
            row << (f.inter.ok ? 1 : 0) << ',' << f.inter.inliers << ',';
            if (f.inter.ok)
                row << cell(f.inter.h(0, 2)) << ',' << cell(f.inter.h(1, 2)) << ','
                    << cell(std::atan2(f.inter.h(1, 0), f.inter.h(0, 0)) * 180.0 / kPi) << ',';
            else
                row << ",,,";
        } else {
            row << ",,,,,";
        }
        if (t < int(r.path.size())) {
            const cv::Matx33d& p = r.path[t];
            row << cell(p(0, 2)) << ',' << cell(p(1, 2)) << ','
                << cell(std::atan2(p(1, 0), p(0, 0)) * 180.0 / kPi) << ',';
        } else {
            row << ",,,";
        }
        row << cell(at(r.residual_jitter_per_frame, t)) << ',' << cell(f.psnr_output_db) << ','
            << cell(f.psnr_input_db) << ',';
        if (f.has_input) {
            row << (f.input_to_output.ok ? 1 : 0) << ',';
            if (f.input_to_output.ok)
                row << cell(f.crop.scale) << ',' << cell(f.crop.cropping) << ','
                    << cell(f.crop.distortion) << ',';
            else
                row << ",,,";
        } else {
            row << ",,,,";
        }
        row << (f.has_clean ? (f.clean_to_output.ok ? "1" : "0") : "") << ',';
        row << cell(at(r.true_jitter_per_frame, t)) << ',' << cell(at(r.follow_error_per_frame, t))
            << ',';
        if (r.estimation)
            row << cell(at(r.estimation->per_frame_px, t)) << ','
                << cell(at(r.estimation->per_frame_deg, t));
        else
            row << ',';
        row << ',' << cell(f.black_border);
        out << row.str() << '\n';
    }
}

}  // namespace disstab::metrics
