#include "metrics/analyser.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace disstab::metrics {

namespace {

// Scales coordinates of a frame of size `from` to a frame of size `to`.
cv::Matx33d size_change(cv::Size from, cv::Size to) {
    return {double(to.width) / from.width, 0, 0, 0, double(to.height) / from.height, 0, 0, 0, 1};
}

std::optional<double> mean_of(const std::vector<double>& v) {
    if (v.empty()) return std::nullopt;
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
}

std::optional<double> min_of(const std::vector<double>& v) {
    if (v.empty()) return std::nullopt;
    return *std::min_element(v.begin(), v.end());
}

}  // namespace

const char* truth_source_name(TruthSource s) {
    switch (s) {
        case TruthSource::Clean:
            return "clean";
        case TruthSource::TruthAndMotion:
            return "truth+motion";
        case TruthSource::TruthAndInput:
            return "truth+input";
        case TruthSource::None:
            break;
    }
    return "none";
}

Analyser::Analyser(const AnalyserOptions& options) : options_(options), matcher_(options.features) {
    if (!(options_.itf_centre_fraction > 0.0 && options_.itf_centre_fraction <= 1.0))
        throw std::invalid_argument("ITF centre fraction must be in (0, 1]");
    if (options_.jitter_radius < 1) throw std::invalid_argument("jitter radius must be at least 1");
    if (options_.low_bins < 1) throw std::invalid_argument("low bins must be at least 1");
}

void Analyser::push(const cv::Mat& output, const cv::Mat& input, const cv::Mat& clean) {
    if (output.empty()) throw std::invalid_argument("Analyser::push: empty output frame");
    if (records_.empty()) {
        output_size_ = output.size();
    } else if (output.size() != output_size_) {
        throw std::invalid_argument("Analyser::push: the output frame size changed");
    }

    FrameRecord r;
    r.frame = int(records_.size());
    const cv::Mat out_grey = to_grey(output).clone();
    FrameFeatures out_features = matcher_.detect(out_grey);
    r.black_border = black_border_fraction(out_grey);
    if (!prev_output_grey_.empty()) {
        r.inter = matcher_.motion(prev_output_features_, out_features,
                                  prev_camera_cells_.empty() ? nullptr : &prev_camera_cells_);
        prev_camera_cells_ = r.inter.cell_mask;
        r.psnr_output_db = psnr_db(prev_output_grey_, out_grey, options_.itf_centre_fraction,
                                   options_.psnr_cap_db);
    }

    if (!input.empty()) {
        if (input_size_.empty()) input_size_ = input.size();
        if (input.size() != input_size_)
            throw std::invalid_argument("Analyser::push: the input frame size changed");
        r.has_input = true;
        const cv::Mat in_grey = to_grey(input).clone();
        if (!prev_input_grey_.empty())
            r.psnr_input_db = psnr_db(prev_input_grey_, in_grey, options_.itf_centre_fraction,
                                      options_.psnr_cap_db);
        r.input_to_output = matcher_.homography(matcher_.detect(in_grey), out_features);
        if (r.input_to_output.ok) {
            // Output coordinates rescaled to the input frame: a plain resize is no crop.
            cv::Matx33d h = size_change(output_size_, input_size_) * r.input_to_output.h;
            r.input_to_output.h = h * (1.0 / h(2, 2));
            r.crop = crop_distortion(r.input_to_output.h);
        }
        prev_input_grey_ = in_grey;
    } else {
        prev_input_grey_.release();
    }

    if (!clean.empty()) {
        if (clean_size_.empty()) clean_size_ = clean.size();
        if (clean.size() != clean_size_)
            throw std::invalid_argument("Analyser::push: the clean frame size changed");
        r.has_clean = true;
        r.clean_to_output = matcher_.similarity(matcher_.detect(clean), out_features);
        if (r.clean_to_output.ok) {
            cv::Matx33d h = size_change(output_size_, clean_size_) * r.clean_to_output.h;
            r.clean_to_output.h = h * (1.0 / h(2, 2));
        }
    }

    prev_output_grey_ = out_grey;
    prev_output_features_ = std::move(out_features);
    records_.push_back(std::move(r));
}

Report Analyser::finish(const std::vector<TruthRow>* truth,
                        const std::vector<MotionRow>* motion) const {
    Report rep;
    rep.options = options_;
    rep.frames = int(records_.size());
    rep.output_size = output_size_;
    rep.input_size = input_size_;
    rep.clean_size = clean_size_;
    rep.per_frame = records_;
    const int n = rep.frames;

    // Output path, stability, residual jitter.
    std::vector<cv::Matx33d> inter;
    for (int t = 1; t < n; ++t) {
        const auto& f = records_[t].inter;
        inter.push_back(f.ok ? f.h : cv::Matx33d::eye());
        if (!f.ok) ++rep.inter_frame_failures;
    }
    rep.path = accumulate_path(inter);
    if (n == 0) rep.path.clear();
    const int work_width = options_.features.work_width;
    const double work_scale =
        output_size_.width > work_width ? double(work_width) / output_size_.width : 1.0;
    rep.stability =
        stability_score(rep.path, options_.low_bins, still_floor(output_size_, work_scale));
    if (!rep.stability)
        rep.notes.push_back("stability: needs at least " +
                            std::to_string(2 * (options_.low_bins + 1)) + " frames");
    if (auto j = high_pass_corner_rms(rep.path, output_size_, options_.jitter_radius)) {
        rep.residual_jitter_px = j->rms_px;
        rep.residual_jitter_per_frame = j->per_frame_px;
        if (j->radius != options_.jitter_radius)
            rep.notes.push_back("short clip: moving-average radius " + std::to_string(j->radius) +
                                " frames instead of " + std::to_string(options_.jitter_radius));
    } else {
        rep.notes.push_back("residual_jitter_px: needs at least 5 frames");
    }
    if (rep.inter_frame_failures > 0)
        rep.notes.push_back(std::to_string(rep.inter_frame_failures) +
                            " output frame pair(s) without a camera-motion fit: identity used");

    // Cropping, distortion, ITF.
    std::vector<double> crops, distortions, psnr_out, psnr_in;
    for (const auto& r : records_) {
        if (r.has_input) {
            ++rep.input_frames;
            if (r.input_to_output.ok) {
                crops.push_back(r.crop.cropping);
                distortions.push_back(r.crop.distortion);
            } else {
                ++rep.input_output_failures;
            }
        }
        if (r.has_clean) ++rep.clean_frames;
        if (std::isfinite(r.psnr_output_db)) psnr_out.push_back(r.psnr_output_db);
        if (std::isfinite(r.psnr_input_db)) psnr_in.push_back(r.psnr_input_db);
    }
    rep.cropping_mean = mean_of(crops);
    rep.cropping_min = min_of(crops);
    rep.distortion_mean = mean_of(distortions);
    rep.distortion_min = min_of(distortions);
    if (rep.input_frames == 0)
        rep.notes.push_back("cropping, distortion, itf_gain: need --input");
    else if (crops.empty())
        rep.notes.push_back(
            "cropping, distortion: no input frame could be registered on its output frame");
    if (rep.input_output_failures > 0 && !crops.empty())
        rep.notes.push_back(
            std::to_string(rep.input_output_failures) +
            " frame(s) without an input->output homography: left out of cropping/distortion");
    rep.itf_db = mean_of(psnr_out);
    rep.itf_input_db = mean_of(psnr_in);
    if (rep.itf_db && rep.itf_input_db) rep.itf_gain_db = *rep.itf_db - *rep.itf_input_db;

    if (n > 0) {
        double sum = 0.0, worst = 0.0;
        int showing = 0;
        for (const auto& r : records_) {
            sum += r.black_border;
            worst = std::max(worst, r.black_border);
            showing += r.black_border > kBlackFrameThreshold;
        }
        rep.black_border_mean = sum / n;
        rep.black_border_max = worst;
        rep.black_border_frames = double(showing) / n;
    }

    // Ground truth.
    if (truth && motion) {
        // Over the analysed frames only, like everything else (--max-frames).
        std::vector<MotionRow> analysed;
        for (const auto& row : *motion)
            if (row.frame < n) analysed.push_back(row);
        rep.estimation = estimation_error(*truth, analysed);
        if (!rep.estimation) rep.notes.push_back("estimation_error: no frame in both CSVs");
    } else {
        rep.notes.push_back("estimation_error: needs --truth and --motion");
    }

    std::vector<cv::Matx33d> shown;  // D_t: output vs intended
    cv::Size truth_size = !input_size_.empty() ? input_size_ : output_size_;
    if (rep.clean_frames == n && n > 0) {
        std::vector<std::optional<cv::Matx33d>> fits;
        for (const auto& r : records_) {
            if (r.clean_to_output.ok) {
                fits.push_back(r.clean_to_output.h);
            } else {
                fits.emplace_back();
                ++rep.clean_failures;
            }
        }
        if (rep.clean_failures * 2 <= n) {
            // Hold the previous fit over failures: the identity truth (intended == pose).
            std::vector<TruthRow> identity(n);
            shown = output_vs_intended(identity, fits, clean_size_);
            truth_size = clean_size_;
            rep.truth_source = TruthSource::Clean;
        } else {
            rep.notes.push_back(
                "clean: fewer than half of the output frames registered on the clean frames");
        }
    } else if (rep.clean_frames > 0) {
        rep.notes.push_back("clean: the clean video is shorter than the output; not used");
    }
    if (shown.empty() && truth && !truth->empty()) {
        const int count = std::min(n, int(truth->size()));
        if (motion) {
            auto m = corrections_as_matrices(*motion, count, truth_size);
            shown = output_vs_intended(*truth, m, truth_size);
            if (!shown.empty()) rep.truth_source = TruthSource::TruthAndMotion;
        }
        if (shown.empty() && rep.input_frames > 0) {
            std::vector<std::optional<cv::Matx33d>> m(count);
            for (int t = 0; t < count; ++t)
                if (records_[t].has_input && records_[t].input_to_output.ok)
                    m[t] = records_[t].input_to_output.h;
            shown = output_vs_intended(*truth, m, truth_size);
            if (!shown.empty()) rep.truth_source = TruthSource::TruthAndInput;
        }
        if (count < n)
            rep.notes.push_back(
                "truth CSV has fewer rows than the output has frames; truth metrics over " +
                std::to_string(count) + " frames");
    }
    if (!shown.empty()) {
        if (auto j = high_pass_corner_rms(shown, truth_size, options_.jitter_radius)) {
            rep.true_residual_jitter_px = j->rms_px;
            rep.true_jitter_per_frame = j->per_frame_px;
        }
        if (auto f = low_pass_corner_rms(shown, truth_size, options_.jitter_radius, true)) {
            rep.follow_error_px = f->rms_px;
            rep.follow_error_per_frame = f->per_frame_px;
        }
    } else {
        rep.notes.push_back(
            "true_residual_jitter_px, follow_error_px: need --clean, or --truth with --motion "
            "(correction columns) or with --input");
    }
    return rep;
}

Report analyse(const std::vector<cv::Mat>& output, const std::vector<cv::Mat>& input,
               const std::vector<cv::Mat>& clean, const std::vector<TruthRow>* truth,
               const std::vector<MotionRow>* motion, const AnalyserOptions& options) {
    Analyser a(options);
    for (std::size_t i = 0; i < output.size(); ++i)
        a.push(output[i], i < input.size() ? input[i] : cv::Mat(),
               i < clean.size() ? clean[i] : cv::Mat());
    return a.finish(truth, motion);
}

}  // namespace disstab::metrics
