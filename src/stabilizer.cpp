#include "disstab/stabilizer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "io/transform_log.hpp"
#include "plan/constrained_planner.hpp"
#include "util/worker_pool.hpp"
#include "warp/affine_compensator.hpp"

namespace disstab {

Stabilizer::Stabilizer(const StabilizerConfig& config, Logger log, StageFactory stages)
    : config_(config), log_(std::move(log)), make_stages_(std::move(stages)), correction_(config) {
    build();
    open_files();
}

Stabilizer::~Stabilizer() = default;

void Stabilizer::build() {
    if (!(config_.analysis_scale > 0.0 && config_.analysis_scale <= 1.0))
        throw std::invalid_argument("analysis scale must be in (0, 1]");
    stages_ = make_stages_(config_);
    if (!stages_.estimator || !stages_.check || !stages_.camera_path || !stages_.planner ||
        !stages_.compensator)
        throw std::invalid_argument("Stabilizer: the stage factory left a stage out");
    make_pool();
    correction_.configure(config_);
    input_.reset();
    warned_input_ = false;
    recorded_plan_.clear();
    if (!config_.transform_input.empty())
        input_ = std::make_unique<TransformLog>(TransformLog::read(config_.transform_input));
    restart();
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

// A rebuild restarts the path, but the frames already pushed are finished
// first, with the path and the settings they were pushed under, and stay
// poppable: the caller loses nothing across a reconfiguration.
void Stabilizer::configure(const StabilizerConfig& config) {
    const bool rebuild = needs_rebuild(config_, config);
    if (rebuild) decide_planned();
    config_ = config;
    if (rebuild) {
        build();
        log(LogLevel::Info, "configuration changed: estimator and planner rebuilt, path reset");
    } else {
        stages_.check->retune(config_);
        stages_.camera_path->retune(config_);
        stages_.planner->retune(config_);
        correction_.configure(config_);
        make_pool();
    }
    open_files();
}

void Stabilizer::log(LogLevel level, const std::string& text) const {
    if (log_) log_(level, text);
}

void Stabilizer::reset() {
    queue_.clear();
    restart();
}

// Everything but the decided results.
void Stabilizer::restart() {
    have_prev_ = false;
    while (!queue_.empty() && !queue_.back().decided) queue_.pop_back();
    renderer_.reset();
    stages_.estimator->reset();
    stages_.check->restart();
    stages_.camera_path->restart();
    stages_.planner->reset();
}

// transform-input=correction decides every frame at once.
int Stabilizer::latency_frames() const {
    if (input_ && (config_.transform_input_mode == TransformInputMode::Correction ||
                   config_.smoother == SmootherKind::Planner))
        return 0;
    return stages_.planner->lookahead_frames();
}

void Stabilizer::push(const cv::Mat& frame, LumaSource source, std::int64_t pts_ns) {
    if (frame.type() != luma_source_type(source) || frame.empty())
        throw std::invalid_argument("Stabilizer::push: frame type does not match its luma source");

    FrameResult result;
    result.index = pushed_++;
    result.pts_ns = pts_ns;
    result.size = frame.size();
    if (input_)
        push_from_file(result);
    else
        push_analysed(result, frame, source);
}

// Motion source: the estimator, on the frame scaled to the analysis size.
void Stabilizer::push_analysed(FrameResult& result, const cv::Mat& frame, LumaSource source) {
    const ScopedWorkerPool threads(pool_.get());
    // A fixed working resolution: the scale, capped so that the longer side
    // stays within analysis_max_px (estimation costs the same at 1080p as at
    // 960x720).
    double s = config_.analysis_scale;
    if (config_.analysis_max_px > 0)
        s = std::min(s, double(config_.analysis_max_px) / std::max(frame.cols, frame.rows));
    const cv::Size analysis_size(int(std::lround(frame.cols * s)),
                                 int(std::lround(frame.rows * s)));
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
            const cv::Size full = frame.size();
            // Every measurement passes the estimate check before the path
            // takes it; a pair that is not prev -> curr is against a
            // reference frame.
            stages_.camera_path->advance(result, prev_analysis_, curr_analysis_,
                                         [&](const cv::Mat& from, const cv::Mat& to) {
                                             return stages_.check->check(
                                                 from, to, estimate_full_res(from, to, full), full,
                                                 from.data == prev_analysis_.data);
                                         });
            result.correction_gain = stages_.check->correction_gain(result.estimate);
        } else if (have_prev_) {
            discontinuity();  // analysis size changed under us
        }
        stages_.camera_path->offer_reference(result, curr_analysis_);
        std::swap(prev_analysis_, curr_analysis_);
        have_prev_ = true;
    }
    plan(result);
}

// Camera path to planner: the frame waits in the queue for its plan.
void Stabilizer::plan(FrameResult& result) {
    const ZoomedTransform& raw = stages_.camera_path->raw();
    result.raw_path = raw.rigid;
    result.raw_zoom = raw.zoom;
    if (result.reanchored) stages_.planner->reference_changed();
    stages_.planner->push(raw, result.size);
    queue_.push_back({result, false});
}

// Motion source, transform-input: the file replaces the estimator (and, for
// Correction, the camera path and the planner), de-normalised to this
// frame's size.
void Stabilizer::push_from_file(FrameResult& result) {
    const TransformRecord* rec = input_->find(result.index, result.pts_ns);
    const bool correction_mode = config_.transform_input_mode == TransformInputMode::Correction;
    if (!rec) {
        if (!warned_input_) {
            log(LogLevel::Warning, "transform file '" + config_.transform_input +
                                       "' has no record for frame " + std::to_string(result.index) +
                                       "; frames without one pass uncorrected");
            warned_input_ = true;
        }
        if (correction_mode) {
            correction_.decide(result);
            queue_.push_back({result, true});
        } else {
            discontinuity();
            plan(result);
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
        correction_.replay(result, rec->zoom);
        queue_.push_back({result, true});
        return;
    }
    // Resmooth: the file's raw path through this stabilizer's planner. A
    // frame the writer did not analyse started a new path there.
    if (!rec->analysed) discontinuity();
    stages_.camera_path->set({denormalised(rec->raw, size), 1.0});
    if (config_.smoother == SmootherKind::Planner) {
        // Two-pass: the whole recorded path is planned once, so the frame
        // is decided now (no latency).
        result.raw_path = denormalised(rec->raw, size);
        result.raw_zoom = 1.0;
        result.smoothed_path = recorded_plan(size)[std::size_t(rec - input_->records().data())];
        correction_.decide(result);
        queue_.push_back({result, true});
        return;
    }
    plan(result);
}

// transform-input-mode=resmooth with smoother=planner: the planned path of
// every record of the file at this frame size, each run of analysed records
// (a path restarts at a record the writer did not analyse) planned whole.
const std::vector<RigidTransform>& Stabilizer::recorded_plan(cv::Size size) {
    if (size == recorded_plan_size_ && !recorded_plan_.empty()) return recorded_plan_;
    const std::vector<TransformRecord>& records = input_->records();
    recorded_plan_.assign(records.size(), RigidTransform{});
    std::size_t start = 0;
    while (start < records.size()) {
        std::size_t end = start + 1;
        while (end < records.size() && records[end].analysed) ++end;
        std::vector<RigidTransform> raw;
        for (std::size_t i = start; i < end; ++i) raw.push_back(denormalised(records[i].raw, size));
        const std::vector<RigidTransform> plan =
            plan_recorded_path(raw, config_.planner, config_.border.crop_budget, size);
        std::copy(plan.begin(), plan.end(), recorded_plan_.begin() + std::ptrdiff_t(start));
        start = end;
    }
    recorded_plan_size_ = size;
    return recorded_plan_;
}

// Scaled first, the luma taken after (src/luma_source.cpp).
void Stabilizer::analysis_frame(const cv::Mat& frame, LumaSource source, cv::Size size) {
    luma_to_analysis(frame, source, size, curr_analysis_, scratch_);
}

MotionEstimate Stabilizer::estimate_full_res(const cv::Mat& from, const cv::Mat& to,
                                             cv::Size full) const {
    MotionEstimate e = stages_.estimator->estimate(from, to);
    // Back to full-resolution pixels: per axis, since rounding makes the two
    // scale factors differ slightly.
    e.motion.dx_px *= double(full.width) / from.cols;
    e.motion.dy_px *= double(full.height) / from.rows;
    return e;
}

void Stabilizer::discontinuity() {
    decide_planned();
    have_prev_ = false;
    stages_.check->restart();
    stages_.camera_path->restart();
    stages_.planner->reset();
}

// Every frame waiting for the planner gets its plan now (the planner
// drained): the path they had ends here.
void Stabilizer::decide_planned() {
    stages_.planner->drain();
    for (Queued& q : queue_) {
        if (q.decided) continue;
        const std::optional<ZoomedTransform> planned = stages_.planner->pop();
        if (!planned) break;
        q.result.smoothed_path = planned->rigid;
        q.result.smoothed_zoom = planned->zoom;
        correction_.decide(q.result);
        q.decided = true;
    }
    // none left unless the planner lost some
    while (!queue_.empty() && !queue_.back().decided) queue_.pop_back();
}

std::optional<FrameResult> Stabilizer::pop() {
    if (queue_.empty()) return std::nullopt;
    Queued& front = queue_.front();
    if (!front.decided) {
        const std::optional<ZoomedTransform> planned = stages_.planner->pop();
        if (!planned) return std::nullopt;
        front.result.smoothed_path = planned->rigid;
        front.result.smoothed_zoom = planned->zoom;
        correction_.decide(front.result);
    }
    FrameResult r = std::move(front.result);
    queue_.pop_front();
    if (writer_) writer_->write(r);
    return r;
}

void Stabilizer::render(const FrameResult& result, const std::vector<cv::Mat>& in,
                        std::vector<cv::Mat>& out, const std::vector<PlaneFormat>& planes) {
    const ScopedWorkerPool threads(pool_.get());
    renderer_.render(*stages_.compensator, config_.border.kind, result, in, out, result.size,
                     planes);
}

void Stabilizer::drain() {
    stages_.planner->drain();
}

}  // namespace disstab
