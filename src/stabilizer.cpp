#include "disstab/stabilizer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "disstab/factory.hpp"
#include "io/transform_log.hpp"
#include "warp/affine_compensator.hpp"
#include "warp/correction_limits.hpp"
#include "util/worker_pool.hpp"

namespace disstab {

namespace {

// motion-model=similarity smooths log(zoom) with a smoother built for
// pixels: scaled to the displacement it causes at the frame corner.
double zoom_lever_px(cv::Size size) { return 0.5 * std::hypot(size.width, size.height); }

bool is_zoom_border(BorderKind kind) {
    return kind == BorderKind::Crop || kind == BorderKind::AdaptiveZoom;
}

}  // namespace

Stabilizer::Stabilizer(const StabilizerConfig& config, Logger log)
    : config_(config), log_(std::move(log)) {
    build();
    open_files();
}

Stabilizer::~Stabilizer() = default;

void Stabilizer::build() {
    if (!(config_.analysis_scale > 0.0 && config_.analysis_scale <= 1.0))
        throw std::invalid_argument("analysis scale must be in (0, 1]");
    estimator_ = make_estimator(config_);
    smoother_ = make_smoother(config_);
    zoom_smoother_ =
        config_.motion_model == MotionModel::Similarity ? make_smoother(config_) : nullptr;
    compensator_ = make_compensator(config_);
    make_pool();
    zoom_policy_.configure(config_.border, config_.limits);
    input_.reset();
    warned_input_ = false;
    if (!config_.transform_input.empty())
        input_ = std::make_unique<TransformLog>(TransformLog::read(config_.transform_input));
    reset();
}

// The stabilizer's own threads (config.threads, 0: one per core): its
// parallel loops run there and on the calling thread, never on a pool shared
// with the rest of the process (docs/architecture.md, threads).
void Stabilizer::make_pool() {
    const int wanted = config_.threads > 0 ? config_.threads : 0;
    if (pool_ && pool_threads_ == wanted) return;
    pool_ = std::make_unique<WorkerPool>(wanted);
    pool_threads_ = wanted;
}

// The output file outlives rebuilds: it is one file per stream.
void Stabilizer::open_files() {
    if (config_.transform_output == writer_path_) return;
    writer_.reset();
    writer_path_.clear();
    if (config_.transform_output.empty()) return;
    writer_ = std::make_unique<TransformWriter>(config_.transform_output);
    writer_path_ = config_.transform_output;
}

void Stabilizer::configure(const StabilizerConfig& config) {
    const bool rebuild = needs_rebuild(config_, config);
    config_ = config;
    if (rebuild) {
        build();
        log(LogLevel::Info, "configuration changed: estimator and smoother rebuilt, path reset");
    } else {
        smoother_->retune(config_);
        if (zoom_smoother_) zoom_smoother_->retune(config_);
        zoom_policy_.configure(config_.border, config_.limits);
        make_pool();
    }
    open_files();
}

void Stabilizer::log(LogLevel level, const std::string& text) const {
    if (log_) log_(level, text);
}

void Stabilizer::reset() {
    have_prev_ = false;
    have_reference_ = false;
    raw_path_ = {};
    raw_zoom_ = 1.0;
    pending_.clear();
    ready_.clear();
    renderer_.reset();
    if (estimator_) estimator_->reset();
    if (smoother_) smoother_->reset();
    if (zoom_smoother_) zoom_smoother_->reset();
}

// Tripod and transform-input=correction decide every frame at once.
int Stabilizer::latency_frames() const {
    if (input_ ? config_.transform_input_mode == TransformInputMode::Correction : config_.tripod)
        return 0;
    return smoother_->lookahead_frames();
}

void Stabilizer::push(const cv::Mat& frame, LumaSource source, std::int64_t pts_ns) {
    const int expected = source == LumaSource::Grey ? CV_8UC1 : CV_8UC4;
    if (frame.type() != expected || frame.empty())
        throw std::invalid_argument("Stabilizer::push: frame type does not match its luma source");

    FrameResult result;
    result.index = pushed_++;
    result.pts_ns = pts_ns;
    result.size = frame.size();
    if (input_) {
        push_from_file(result);
        return;
    }
    const ScopedWorkerPool threads(pool_.get());
    // A fixed working resolution: the scale, capped so that the longer side
    // stays within analysis_max_px (estimation costs the same at 1080p as at
    // 960x720).
    double s = config_.analysis_scale;
    if (config_.analysis_max_px > 0)
        s = std::min(s, double(config_.analysis_max_px) / std::max(frame.cols, frame.rows));
    const cv::Size analysis_size(int(std::lround(frame.cols * s)), int(std::lround(frame.rows * s)));
    const bool big_enough = analysis_size.width >= config_.min_analysis_px &&
                            analysis_size.height >= config_.min_analysis_px;

    if (!big_enough) {
        if (!warned_small_) {
            log(LogLevel::Warning, "frames of " + std::to_string(frame.cols) + "x" +
                                       std::to_string(frame.rows) +
                                       " are too small to analyse at this analysis scale; "
                                       "passing them through unchanged");
            warned_small_ = true;
        }
        // Treated as a discontinuity: the path restarts, so the correction of
        // this frame and of the next analysable one is the identity.
        discontinuity();
    } else {
        analysis_frame(frame, source, analysis_size);
        if (have_prev_ && prev_analysis_.size() == curr_analysis_.size()) {
            advance_path(result, frame.size());
        } else if (have_prev_) {
            discontinuity();  // analysis size changed under us
        }
        if ((config_.compensation == CompensationKind::Reference || config_.tripod) &&
            (!have_reference_ || result.reanchored)) {
            curr_analysis_.copyTo(reference_analysis_);
            reference_path_ = raw_path_;
            reference_zoom_ = raw_zoom_;
            have_reference_ = true;
            result.reanchored = true;
        }
        std::swap(prev_analysis_, curr_analysis_);
        have_prev_ = true;
    }

    result.raw_path = raw_path_;
    result.raw_zoom = raw_zoom_;
    if (config_.tripod) {
        // No intended motion: the output holds the reference's view.
        result.smoothed_path = have_reference_ ? reference_path_ : raw_path_;
        result.smoothed_zoom = have_reference_ ? reference_zoom_ : raw_zoom_;
        finish_result(result, true);
        ready_.push_back(result);
        return;
    }
    smoother_->push(raw_path_);
    if (zoom_smoother_) zoom_smoother_->push({std::log(raw_zoom_) * zoom_lever_px(frame.size()), 0, 0});
    pending_.push_back(result);
}

// transform-input: the file replaces the estimator (and, for Correction, the
// smoother), de-normalised to this frame's size.
void Stabilizer::push_from_file(FrameResult& result) {
    const TransformRecord* rec = input_->find(result.index, result.pts_ns);
    const bool correction_mode = config_.transform_input_mode == TransformInputMode::Correction;
    if (!rec) {
        if (!warned_input_) {
            log(LogLevel::Warning, "transform file '" + config_.transform_input + "' has no record for frame " +
                                       std::to_string(result.index) +
                                       "; frames without one pass uncorrected");
            warned_input_ = true;
        }
        if (correction_mode) {
            finish_result(result, true);
            ready_.push_back(result);
        } else {
            discontinuity();
            result.raw_path = raw_path_;
            smoother_->push(raw_path_);
            pending_.push_back(result);
        }
        return;
    }
    const cv::Size size = result.size;
    result.analysed = rec->analysed;
    result.estimate.motion = denormalised(rec->motion, size);
    result.estimate.confidence = rec->confidence;
    result.estimate.ok = rec->analysed && rec->confidence >= config_.min_confidence;
    if (correction_mode) {
        result.raw_path = denormalised(rec->raw, size);
        result.smoothed_path = denormalised(rec->smoothed, size);
        result.correction = denormalised(rec->correction, size);
        result.limited = limit_correction(result.correction, config_.limits);
        result.zoom = is_zoom_border(config_.border.kind)
                          ? zoom_policy_.next({result.correction, 1.0}, size)
                          : rec->zoom;
        ready_.push_back(result);
        return;
    }
    // Resmooth: the file's raw path through this stabilizer's smoother. A
    // frame the writer did not analyse started a new path there.
    if (!rec->analysed) discontinuity();
    raw_path_ = denormalised(rec->raw, size);
    raw_zoom_ = 1.0;
    result.raw_path = raw_path_;
    smoother_->push(raw_path_);
    pending_.push_back(result);
}

// The correction takes this frame from the raw path to the smoothed one:
// smoothed o raw^-1, clamped by the limits, then the border zoom on top.
void Stabilizer::finish_result(FrameResult& r, bool from_path) {
    if (from_path) {
        // Exactly the identity when the smoother kept the path (smoother=none):
        // composing with the inverse would leave rounding residue of 1e-16.
        const bool unchanged = r.smoothed_path.dx_px == r.raw_path.dx_px &&
                               r.smoothed_path.dy_px == r.raw_path.dy_px &&
                               r.smoothed_path.angle_rad == r.raw_path.angle_rad &&
                               r.smoothed_zoom == r.raw_zoom;
        const ZoomedTransform c =
            unchanged ? ZoomedTransform{}
                      : compose(ZoomedTransform{r.smoothed_path, r.smoothed_zoom}, inverse(r.raw_view()));
        r.correction = c.rigid;
        r.zoom = c.zoom;
    }
    r.limited = limit_correction(r.correction, config_.limits);
    r.zoom *= zoom_policy_.next(r.applied(), r.size);
}

// Scale first, then convert colour: the conversion then runs on s^2 of the
// pixels. INTER_AREA averages, which also suppresses noise.
void Stabilizer::analysis_frame(const cv::Mat& frame, LumaSource source, cv::Size size) {
    if (source == LumaSource::Grey) {
        if (size == frame.size())
            frame.copyTo(curr_analysis_);
        else if (!area_downscale(frame, curr_analysis_, size))  // the same pixels, faster (x3, x4...)
            cv::resize(frame, curr_analysis_, size, 0, 0, cv::INTER_AREA);
        return;
    }
    const cv::Mat* colour = &frame;
    if (size != frame.size()) {
        cv::resize(frame, scratch_, size, 0, 0, cv::INTER_AREA);
        colour = &scratch_;
    }
    cv::cvtColor(*colour, curr_analysis_,
                 source == LumaSource::RGBA ? cv::COLOR_RGBA2GRAY : cv::COLOR_BGRA2GRAY);
}

MotionEstimate Stabilizer::estimate_full_res(const cv::Mat& from, const cv::Mat& to,
                                             cv::Size full) const {
    MotionEstimate e = estimator_->estimate(from, to);
    // Back to full-resolution pixels: per axis, since rounding makes the two
    // scale factors differ slightly.
    e.motion.dx_px *= double(full.width) / from.cols;
    e.motion.dy_px *= double(full.height) / from.rows;
    return e;
}

// Frame to frame, the path accumulates every estimate and so every error:
// a random walk. Against a reference frame the error of frame n is that of
// one estimate, until the reference is lost (too far, too weak) and the
// current frame, reached frame to frame once, becomes the new anchor.
void Stabilizer::advance_path(FrameResult& result, cv::Size full) {
    result.analysed = true;
    if ((config_.compensation == CompensationKind::Reference || config_.tripod) && have_reference_) {
        const MotionEstimate to_ref = estimate_full_res(reference_analysis_, curr_analysis_, full);
        const ReferenceOptions& ro = config_.reference;
        const double reach = ro.max_offset_fraction * std::min(full.width, full.height);
        const bool held = to_ref.ok && to_ref.confidence >= std::max(ro.min_confidence, config_.min_confidence) &&
                          std::hypot(to_ref.motion.dx_px, to_ref.motion.dy_px) <= reach &&
                          std::fabs(deg_from_rad(to_ref.motion.angle_rad)) <= ro.max_angle_deg;
        if (held) {
            const ZoomedTransform path = compose(ZoomedTransform{to_ref.motion, to_ref.scale},
                                                 ZoomedTransform{reference_path_, reference_zoom_});
            result.estimate = to_ref;
            // report frame to frame
            const ZoomedTransform step = compose(path, inverse(ZoomedTransform{raw_path_, raw_zoom_}));
            result.estimate.motion = step.rigid;
            result.estimate.scale = step.zoom;
            raw_path_ = path.rigid;
            raw_zoom_ = path.zoom;
            return;
        }
        result.reanchored = true;
    }
    result.estimate = estimate_full_res(prev_analysis_, curr_analysis_, full);
    trust_or_hold(result.estimate);
    const ZoomedTransform path = compose(ZoomedTransform{result.estimate.motion, result.estimate.scale},
                                         ZoomedTransform{raw_path_, raw_zoom_});
    raw_path_ = path.rigid;
    raw_zoom_ = path.zoom;
}

// An untrusted estimate (scene cut, flash, motion out of reach) becomes "no
// motion": the path holds, so the picture does not swing by a bogus jump; the
// confidence is kept for the application to see.
void Stabilizer::trust_or_hold(MotionEstimate& e) const {
    if (e.ok && e.confidence >= config_.min_confidence) return;
    e.ok = false;
    e.motion = {};
    e.scale = 1.0;
}

void Stabilizer::discontinuity() {
    finish_pending();
    have_prev_ = false;
    have_reference_ = false;
    raw_path_ = {};
    raw_zoom_ = 1.0;
    smoother_->reset();
    if (zoom_smoother_) zoom_smoother_->reset();
}

void Stabilizer::finish_pending() {
    drain();
    while (auto r = pop_from_smoother()) ready_.push_back(*r);
    pending_.clear();  // none left unless the smoother lost some
}

std::optional<FrameResult> Stabilizer::pop() {
    std::optional<FrameResult> r;
    if (!ready_.empty()) {
        r = ready_.front();
        ready_.pop_front();
    } else {
        r = pop_from_smoother();
    }
    if (r && writer_) writer_->write(*r);
    return r;
}

void Stabilizer::render(const FrameResult& result, const std::vector<cv::Mat>& in,
                        std::vector<cv::Mat>& out, const std::vector<PlaneFormat>& planes) {
    const ScopedWorkerPool threads(pool_.get());
    renderer_.render(*compensator_, config_.border.kind, result, in, out, result.size, planes);
}

std::optional<FrameResult> Stabilizer::pop_from_smoother() {
    if (pending_.empty()) return std::nullopt;
    std::optional<RigidTransform> smoothed = smoother_->pop_smoothed();
    if (!smoothed) return std::nullopt;
    FrameResult r = pending_.front();
    pending_.pop_front();
    r.smoothed_path = *smoothed;
    r.smoothed_zoom = r.raw_zoom;
    if (zoom_smoother_) {
        if (const std::optional<RigidTransform> z = zoom_smoother_->pop_smoothed())
            r.smoothed_zoom = std::exp(z->dx_px / zoom_lever_px(r.size));
    }
    // The raw path maps the first frame into this one, the smoothed path
    // maps it to where the output should show it: the correction takes this
    // frame to the output, smoothed o raw^-1.
    finish_result(r, true);
    return r;
}

void Stabilizer::drain() {
    smoother_->drain();
    if (zoom_smoother_) zoom_smoother_->drain();
}

}  // namespace disstab
