// Everything that configures a stabilizer, with the defaults the element
// exposes. Options structs carry their defaults in-class.
#pragma once

#include <cstdint>
#include <string>

namespace disstab {

/// Motion estimation methods. The numeric values are part of the element's
/// ABI: gst/gstdisstabenums.cpp static_asserts that its GEnum matches.
enum class MethodKind : int {
    KMeans = 0,  ///< Farneback dense flow + K-means dominant cluster (Rahmaniar 2021)
    Block = 1,   ///< block matching, MSE criterion, median / robust rigid fit (course deck)
    Phase = 2,   ///< phase correlation, global and per tile (course deck)
    Harris = 3,  ///< Harris corners, SSD tracks, robust similarity fit (course deck)
    Anisotropy =
        4,  ///< gradient-anisotropy corners, 41x41 mutual matches, median + pivots (course deck)
};

/// Trajectory smoothers; numeric values mirrored by the element's GEnum.
enum class SmootherKind : int {
    Kalman = 0,         ///< causal constant-velocity Kalman filter
    None = 1,           ///< no smoothing: estimate and report only, frames pass unchanged
    MovingAverage = 2,  ///< centred boxcar over 2*lookahead+1 frames (holds lookahead frames)
    /// The path planned inside the crop budget (src/plan/): a causal gimbal
    /// at lookahead 0 (causal_gimbal.hpp), model-predictive over the window
    /// otherwise, over the whole file with transform-input-mode=resmooth.
    Planner = 3,
};

/// How the camera path is accumulated; values mirrored by the element's GEnum.
enum class CompensationKind : int {
    FrameToFrame = 0,  ///< accumulate the motion between consecutive frames
    Reference = 1,     ///< estimate against a reference frame, re-anchored when it is lost
};

/// Which motion between frames is estimated and corrected; values mirrored
/// by the element's GEnum. Every estimator honours Translation: it fits its
/// usual model and only the translation at the frame centre is kept, angle
/// exactly 0 (a translation-only fit would take a roll's motion of the
/// matched points' centroid for a shift; src/factory.cpp). Similarity
/// adds the zoom between frames where
/// the method fits one (harris); the others fit Rigid under it. No method
/// fits a general affine motion, so there is no Affine.
enum class MotionModel : int {
    Translation = 0,
    Rigid = 1,
    Similarity = 2,
};

/// What the output shows where the corrected frame has no source pixel;
/// values mirrored by the element's GEnum (src/warp/zoom_policy.hpp,
/// src/warp/frame_renderer.hpp).
enum class BorderKind : int {
    Black = 0,         ///< constant black (per plane)
    Replicate = 1,     ///< the nearest edge pixel (cv::BORDER_REPLICATE)
    Reflect = 2,       ///< mirrored about the edge pixel (cv::BORDER_REFLECT_101)
    Crop = 3,          ///< a fixed zoom about the centre that hides the borders
    AdaptiveZoom = 4,  ///< a zoom following the needed correction, rate-bounded
    FillPrevious = 5,  ///< uncovered pixels from the previous output (a mosaic)
};

/// border=crop / adaptive-zoom: how the zoom is chosen (zoom_policy.hpp).
struct BorderOptions {
    BorderKind kind = BorderKind::Black;
    /// crop: the fixed zoom, percent (10: the output is the corrected frame
    /// magnified 1.1x); 0: automatic. adaptive-zoom: the largest zoom, 0:
    /// max_zoom_percent.
    double zoom_percent = 0.0;
    /// adaptive-zoom: largest zoom change per frame, percent (vid.stab's
    /// zoomspeed): 0.25 takes 1.0 to 1.0025 in one frame.
    double zoom_speed_percent = 0.25;
    double max_zoom_percent = 50.0;  ///< no zoom beyond this, whatever the correction
    /// crop automatic: frames over which the zoom is measured before it is
    /// held fixed, and the percentile of the per-frame covering zooms used.
    int warmup_frames = 30;
    double percentile = 0.95;
    double warmup_speed_percent = 1.0;  ///< crop's ramp towards the measured zoom, per frame
    /// adaptive-zoom: the target is the largest covering zoom of the last
    /// hold_frames frames, so the zoom does not follow every shake.
    int hold_frames = 15;
    /// The crop budget, a fraction of the frame (0.08: the output shows the
    /// central 92% of each side): every smoother keeps its corrections
    /// inside it (src/plan/crop_budget.hpp), and border=crop with
    /// zoom_percent 0 zooms by exactly 1 / (1 - crop_budget). 0: no budget
    /// (corrections unbounded; crop measures its zoom over the warm-up).
    double crop_budget = 0.0;
};

/// transform-input: what is taken from the file.
enum class TransformInputMode : int {
    Correction = 0,  ///< the file's applied correction and zoom, as they are
    Resmooth = 1,    ///< the file's raw camera path, smoothed by this stabilizer's smoother
};

/// How the gap statistic draws its reference sets (Tibshirani, Walther and
/// Hastie 2001, section 3): (a) uniform over the bounding box of the data,
/// (b) uniform over a box aligned with the data's principal components.
enum class GapReference : int {
    BoundingBox = 0,
    PrincipalAxes = 1,
};

/// How the camera motion is taken from the sampled flow field. Only
/// LargestCluster is the product; the others exist to measure what it buys
/// (bench/kmeans_ablation.cpp, docs/methods.md).
enum class FlowAggregation : int {
    LargestCluster = 0,   ///< K-means + gap statistic, rigid fit on the largest cluster
    Median = 1,           ///< median of the rotation-compensated flow
    LeastSquaresAll = 2,  ///< plain least-squares rigid fit on every vector
};

/// The dense optical flow behind method=kmeans.
enum class DenseFlowKind : int {
    Farneback = 0,  ///< cv::calcOpticalFlowFarneback, as in Rahmaniar (2021)
    DIS =
        1,  ///< cv::DISOpticalFlow (Kroeger et al. 2016), ultrafast preset: the cheapest (docs/performance.md)
    /// DIS, ultrafast preset, down to pyramid level 1 instead of 2: cheaper
    /// than Farneback (docs/performance.md) and as accurate with a large
    /// moving object (docs/accuracy.md), where the coarser DIS is not.
    DISFine = 2,
    /// DIS fine's inverse search (src/flow/sparse_dis_flow.hpp), its flow
    /// computed only where it is sampled instead of densely: the same flow,
    /// bit for bit, for a fifth fewer instructions per frame.
    DISSparse = 3,
};

struct FarnebackOptions {
    double pyr_scale = 0.5;
    int levels = 3;
    int window_px = 15;
    int iterations = 3;
    int poly_n = 5;
    double poly_sigma = 1.2;
};

struct KMeansFlowOptions {
    /// DIS fine's flow, computed only where it is sampled: the fastest flow as
    /// accurate as Farneback on every accuracy sequence and clip measured
    /// (dis-fine's, bit for bit; docs/performance.md, issue 14).
    DenseFlowKind flow = DenseFlowKind::DISSparse;
    FarnebackOptions farneback;
    int grid_step_px = 8;  ///< flow sampled every grid_step_px (analysis pixels)
    int border_px = 8;     ///< no samples this close to the edge (flow is unreliable there)
    int max_clusters = 6;  ///< upper bound on K; the paper's sqrt(n/2) is capped by this
    int min_clusters = 1;
    int reference_sets = 5;     ///< B in Tibshirani et al.: the real-time budget
    int gap_sample_size = 200;  ///< vectors the gap statistic clusters (subsampled)
    GapReference gap_reference = GapReference::PrincipalAxes;
    FlowAggregation aggregation = FlowAggregation::LargestCluster;
    bool robust_fit = true;  ///< Tukey-reweighted fit inside the cluster, not plain LS
    /// Pick the cluster whose motion explains the most vectors of the whole
    /// field (and fit to those), not the one with the most members.
    bool choose_by_support = true;
    /// Re-measure the winning cluster's points with pyramidal Lucas-Kanade
    /// and fit again (see kmeans_flow_estimator.cpp).
    bool refine_lk = true;
    int lk_points = 150;
    int lk_window_px = 15;
    /// Pyramid levels above the analysis frame (0: none). None: LK starts
    /// where the cluster's fitted motion puts each point, a fraction of a
    /// pixel away, well inside its window; a coarser level cost a second
    /// pyramid and a second pass (9.9 M against 5.4 M instructions per
    /// frame at 320x240) at equal accuracy (docs/performance.md, issue 14).
    int lk_levels = 0;
    int dis_preset =
        0;  ///< flow=dis/dis-fine: cv::DISOpticalFlow preset (0 ultrafast, 1 fast, 2 medium)
    int dis_finest_scale =
        -1;  ///< flow=dis/dis-fine: finest pyramid level (-1: the preset's for dis, 1 for dis-fine)
    double inlier_threshold_px = 1.0;
    double min_texture = 4.0;  ///< minimum eigenvalue of the structure tensor (grey levels^2)
    int min_support = 12;      ///< fewer textured samples than this: no estimate
    /// A weakly textured frame (sky, snow, a plain wall at low contrast):
    /// fewer than weak_frame_samples grid points pass min_texture. Its gate
    /// is then weak_texture_noise_ratio x the frame's noise variance (its
    /// sigma by Immerkaer's estimate, src/frame/noise_level.hpp), at least
    /// min_texture_floor: texture the noise alone does not make (a pure
    /// noise frame's largest eigenvalue is 0.4 sigma^2), where min_texture
    /// alone kept nothing at contrast 0.15 (docs/methods.md). 0: no fallback.
    int weak_frame_samples = 48;
    double weak_texture_noise_ratio = 1.0;
    double min_texture_floor = 0.25;  ///< (grey levels / px)^2
    /// The previous frame moved by the estimate correlates with the current
    /// one (NCC) at least this much, or the confidence is scaled by
    /// ncc / this: unrelated frames are not trusted. 0: no check.
    double min_aligned_correlation = 0.3;
    std::uint64_t seed = 0x5eed;
};

/// method=block: see src/estimators/block_matching_estimator.hpp. Sizes in
/// analysis pixels.
struct BlockMatchingOptions {
    int block_size_px = 16;    ///< square blocks of the previous frame
    int search_range_px = 15;  ///< displacements -range..range searched in x and y
    int block_stride_px = 16;  ///< grid step; widened so that at most max_blocks are matched
    int max_blocks = 300;      ///< bounds the cost at large analysis sizes
    /// Search a half-resolution level (range/2) then refine +-2 at analysis
    /// resolution; false: exhaustive search over the whole range (slower).
    bool coarse_to_fine = true;
    /// A frame in which at least this share of the blocks with a clear
    /// minimum had it on the edge of the range (the motion is beyond it:
    /// extreme shake) is matched again over wide_range_factor x the range,
    /// clipped to the frame. <= 0: never.
    double wide_search_beyond_share = 0.25;
    int wide_range_factor = 2;
    double min_block_variance = 16.0;  ///< grey levels^2: flatter blocks are not matched
    /// Mean squared gradient (grey levels / px)^2 along x and along y implied
    /// by the MSE curvature at the match: below it the match slides along an
    /// edge (aperture problem) and the block is dropped.
    double min_texture = 4.0;
    /// Blocks within this of the robust fit (or 3 sigma of its residuals, if
    /// more) enter the final weighted fit.
    double fit_threshold_px = 0.3;
    double inlier_threshold_px = 1.0;  ///< a block agrees with the motion within this (confidence)
    int min_support = 8;               ///< fewer agreeing blocks: no estimate
    /// A weakly textured frame: fewer than weak_frame_blocks blocks matched
    /// under the gates above. It is matched again with the gates relative to
    /// its noise (sigma by Immerkaer's estimate, src/frame/noise_level.hpp):
    /// variance weak_variance_noise_ratio x sigma^2 (a flat block's is
    /// sigma^2), texture weak_texture_noise_ratio x sigma^2, never under the
    /// floors nor above the fixed gates (docs/methods.md). 0: no fallback.
    int weak_frame_blocks = 32;
    double weak_variance_noise_ratio = 2.0;
    double weak_texture_noise_ratio = 1.0;
    double min_block_variance_floor = 2.0;  ///< grey levels^2
    /// (grey levels / px)^2. Higher than kmeans' floor: the curvature is
    /// tested along x and along y, not as a minimum eigenvalue, so a smooth
    /// diagonal ramp (0.5 and 0.2 grey levels/px) has some along both and
    /// must stay under it.
    double min_texture_floor = 1.0;
};

/// method=phase: see src/estimators/phase_correlation_estimator.hpp.
struct PhaseCorrelationOptions {
    int tiles_x = 4;        ///< sub-windows across ...
    int tiles_y = 4;        ///< ... and down, for the rotation
    int max_tile_px = 128;  ///< larger grid cells get a centred tile of this size (cost)
    /// Motion moving the frame corners by more than this: fit the tiles
    /// again on the current frame with the motion undone (rotation smears
    /// the peaks, large shifts cut the overlap).
    double recentre_min_px = 0.1;
    /// Gaussian low-pass (cycles/px) on the normalised cross-power spectrum:
    /// makes the peak a ~1 px Gaussian, which a 3-point fit locates to
    /// ~0.01 px, and quiets the noisy high frequencies. <= 0: none.
    double peak_sigma = 0.15;
    /// After a motion of m analysis px (at the frame corners) the second
    /// pass low-passes at blur_lowpass_px_cycles / (m - blur_onset_px)
    /// cycles/px when that is under peak_sigma (never under
    /// min_blur_sigma): its motion blur scrambles the phase of the finer
    /// detail. <= 0: peak_sigma always.
    double blur_lowpass_px_cycles = 0.3;
    double blur_onset_px = 3.0;
    double min_blur_sigma = 0.04;
    double min_response = 0.15;      ///< a weaker global peak (0..1) is no estimate
    double min_tile_response = 0.3;  ///< weaker tile peaks are dropped
    int min_tiles = 4;  ///< fewer agreeing tiles: translation only, from the global peak
    double full_confidence_response = 0.5;  ///< a peak this strong counts as certain
    double min_stddev_grey = 2.0;           ///< flatter frames / tiles are not correlated
    /// Tiles within this of the robust fit (or 3 sigma of its residuals, if
    /// more) enter the final weighted fit.
    double fit_threshold_px = 0.3;
    double inlier_threshold_px = 1.0;  ///< a tile agrees with the motion within this (confidence)
};

/// method=harris: see src/estimators/harris_estimator.hpp. Sizes in
/// analysis pixels, gradients in grey levels per pixel.
struct HarrisOptions {
    double k = 0.04;               ///< R = det - k trace^2 (Harris and Stephens)
    double tensor_sigma_px = 1.5;  ///< Gaussian window of the structure tensor
    int max_corners = 200;         ///< strongest corners kept ...
    int min_distance_px = 10;      ///< ... at least this far apart
    /// Weaker than this fraction of a strong R: not a corner. R grows
    /// with contrast^4, so one crisp corner would silence a whole frame at
    /// the 0.01 usual for minimum-eigenvalue detectors.
    double quality_level = 0.001;
    /// The "strongest R" above is that of the corner of this rank (0: the
    /// strongest), so a few tiny bright spots cannot set the threshold.
    int reference_rank = 10;
    double min_response = 10.0;  ///< (grey levels/px)^4: floor on R, what makes a flat frame flat
    int patch_px = 11;           ///< side of the SSD patch (odd)
    /// The pyramid level tracked first is the deepest at least this wide
    /// (but one level down at least): 160 -> level 1 at 320x240, 2 at 960x540.
    /// 0: no coarse level.
    int coarse_width_px = 160;
    int coarse_radius_px = 8;      ///< search radius there, in its pixels (x2^level)
    int search_radius_px = 4;      ///< search radius around the coarse prediction
    int backward_radius_px = 2;    ///< forward-backward search around the corner
    double max_ssd_ratio = 0.8;    ///< best SSD / best SSD >= 2 px away: above, ambiguous
    double max_fb_error_px = 0.5;  ///< forward-backward disagreement allowed
    int fit_iterations = 8;        ///< Tukey reweightings of the similarity fit
    /// Tracks further than this from the motion have no say in the fit
    /// (floor of Tukey's cut-off; cap of the MSAC cost choosing its start).
    double fit_tolerance_px = 0.5;
    int hypotheses = 64;  ///< two-track RANSAC starts of the fit
    /// Report the fitted zoom in MotionEstimate::scale (motion-model=
    /// similarity); otherwise the similarity's rigid part is reported.
    bool report_scale = false;
    double inlier_threshold_px = 1.0;
    int min_support = 12;  ///< fewer agreeing tracks: no estimate
};

/// method=anisotropy: see src/estimators/anisotropy_estimator.hpp. Sizes in
/// analysis pixels, intensities in units of the frame's standard deviation.
struct AnisotropyOptions {
    int window_px = 15;            ///< window of the energy / anisotropy measure, and the patch
    int max_corners = 200;         ///< strongest corners kept ...
    int min_distance_px = 10;      ///< ... at least this far apart
    double max_coherence = 0.5;    ///< ((l1-l2)/(l1+l2))^2 above this: an edge, not a corner
    double quality_level = 0.05;   ///< weaker than this fraction of the strongest: not a corner
    double min_stddev_grey = 2.0;  ///< flatter frames are not normalised (noise would be amplified)
    int search_px = 41;            ///< side of the square search window (the deck's 41x41)
    double mutual_tolerance_px = 1.0;  ///< matching back must land this close to the corner
    double max_radial_cos = 0.9;       ///< rotation: vectors more radial than this are dropped
    double min_arm_px = 20.0;          ///< rotation: points closer to the pivot are dropped
    bool refine_robust = true;         ///< ours: Tukey rigid fit started from the deck's estimate
    int fit_iterations = 10;           ///< its reweightings
    double fit_tolerance_px = 0.5;     ///< floor of its Tukey cut-off: vectors further have no say
    double inlier_threshold_px = 1.0;
    int min_support = 12;  ///< fewer agreeing vectors: no estimate
};

struct KalmanOptions {
    /// Variance of the random acceleration driving the camera path, in
    /// (px/frame^2)^2. Larger follows the raw path more closely.
    double process_noise = 0.0001;
    /// Variance of the raw path around the intended path, in px^2. Larger
    /// smooths more.
    double measurement_noise = 4.0;
    /// Raise the process noise while the innovations keep one sign (the
    /// camera started an intended move): less lag at the start of a pan on
    /// synthetic shake, but real handheld shake is correlated enough to
    /// trigger it and come through (docs/smoothing.md), so it is off.
    bool adaptive = false;
    double adaptive_boost = 32.0;     ///< process noise factor during a manoeuvre
    double adaptive_threshold = 0.9;  ///< one-sidedness of the innovations (0..1) that starts one
};

/// smoother=planner: the weights of the path optimisation
/// (src/plan/path_qp.hpp) and the causal gimbal (src/plan/causal_gimbal.hpp). The
/// path is in pixels (angles in radians; the optimum does not depend on the
/// unit), the weights are relative to follow_weight.
struct PlannerOptions {
    double follow_weight = 1.0;  ///< pull towards the raw path (> 0)
    double velocity_weight = 0.0;
    double acceleration_weight = 2e4;  ///< at 15 frames of look-ahead (constrained_planner.cpp)
    double jerk_weight = 0.0;
    /// Above this frame-to-frame acceleration of the planned path (px per
    /// frame^2; the angle's in px at the budget's lever) the acceleration
    /// term grows linearly, not quadratically (a Huber penalty): the path
    /// may turn into a pan at a point instead of rounding it. 0: pure L2.
    double acceleration_huber_px = 0.0083;
    int huber_iterations = 8;  ///< reweighted solves for the Huber penalty
    /// The window plan's bounds are the crop budget times this (>= 1); its
    /// path is then clamped into the budget itself (window_plan.cpp).
    double plan_budget_slack = 2.0;
    /// Share of the budget's margin the rotation may use; the translation
    /// gets what the planned rotation leaves.
    double angle_share = 0.9;
    /// Committed frames re-planned with the new ones (their raw path
    /// informs the plan, constrained_planner.cpp). 60, not 30: the frame to
    /// commit then sits farther from the plan's free start than the
    /// acceleration term's cut-off (whip-pan 1.43 -> 0.98 px at 15 frames).
    int past_frames = 60;
    /// lookahead 0 (src/plan/causal_gimbal.hpp): the one-sided Gaussian's
    /// sigma, frames, and the share of its lag the straight-line fit buys back.
    double causal_sigma_frames = 30.0;
    double causal_trend_share = 0.3;
    /// The average's lag behind the line (a pan's) may take at most this
    /// share of the budget's margin in x and y; beyond it the line's share
    /// rises until it does not (0: never).
    double causal_lag_margin_share = 0.75;
    /// A fast move (whip pan, sudden yaw; src/plan/fast_move.hpp): a
    /// frame-to-frame corner motion above fast_move_factor times the typical
    /// one and above fast_move_budget_share of the budget's margin (factor
    /// 0: never). At lookahead 0 it is let through with the correction held,
    /// which then fades over causal_offset_fade_frames; the window plan
    /// pulls its path to the raw one there fast_move_follow_scale times as
    /// hard as elsewhere.
    double fast_move_factor = 6.0;
    double fast_move_budget_share = 0.5;
    /// A frame next to a fast move whose motion passes the same test at
    /// this share of fast_move_factor is part of the move (its ramp).
    double fast_move_ramp_share = 0.5;
    /// A fast move of at most this many frame-to-frame motions is a jump (a
    /// jolt, a cut, a wrong estimate): the window plan keeps its correction
    /// across it rather than planning a path through it (window_plan.cpp).
    int fast_move_jump_frames = 2;
    double causal_offset_fade_frames = 30.0;
    /// The causal gimbal's fast moves include their ramps: a motion that
    /// passes the ramp's test is fast after a fast one, and also when it and
    /// the motion before it together pass the full test (causal_gimbal.cpp).
    bool causal_fast_move_ramps = true;
    double fast_move_follow_scale = 30.0;
    /// transform-input-mode=resmooth: the frames of the recording each plan looks ahead.
    int recorded_horizon_frames = 90;
};

/// compensation=reference: when to give up the reference frame.
struct ReferenceOptions {
    double min_confidence = 0.3;       ///< weaker estimates against the reference re-anchor
    double max_offset_fraction = 0.2;  ///< of the smaller frame side: farther re-anchors
    double max_angle_deg = 10.0;       ///< larger rotations from the reference re-anchor
};

/// Bounds on the correction applied to a frame (negative: unlimited), so the
/// picture never runs far out of the window.
struct CorrectionLimits {
    double max_shift_x_px = -1.0;  ///< full-resolution pixels
    double max_shift_y_px = -1.0;
    double max_angle_deg = -1.0;
};

/// The frame's border as a check of every estimate (src/trust/border_probe.hpp).
struct BorderProbeOptions {
    bool enabled = true;
    /// Thickness of the ring, of the smaller side, and at least
    /// min_patch_px analysis pixels: on a plain, noisy background the
    /// phase correlation of 16-px patches had no say in a sixth of the
    /// frames (then the estimate follows the object: 2.7 px RMS motion
    /// error on the 50% object, tests/core/test_hard_scenes.cpp), 20-px
    /// patches in all but one or two (0.33 px). Thicker than 12% reaches the
    /// object there (4.5 px).
    double ring_fraction = 0.10;
    int min_patch_px = 20;
    double min_stddev_grey = 1.0;  ///< flatter patches have no say
    double min_response = 0.03;    ///< weaker phase-correlation peaks have no say
    double tolerance_px = 0.75;    ///< patches agree within this (analysis pixels)
    int min_agreeing = 5;          ///< of the 8 patches, for the border to have a say
    /// A residual this large (analysis px at the corners) means the estimate
    /// followed something other than the border: the border's motion wins.
    double override_px = 0.6;
    /// The low-passed phase correlation (faint patches, blurred frames)
    /// weighs its normalised spectrum by a Gaussian of peak_sigma cycles/px,
    /// narrowed to blur_lowpass_px_cycles / (the frames' motion at the
    /// corners, analysis px) against motion blur, never under
    /// min_blur_sigma (as method=phase).
    double peak_sigma = 0.15;
    double blur_lowpass_px_cycles = 0.5;
    double min_blur_sigma = 0.04;
    /// The low-passed correlation also for patches fainter than this (grey
    /// levels of standard deviation), whose whitened spectrum is mostly
    /// noise; sharper patches of unblurred frames use cv::phaseCorrelate.
    /// The plain background of large-object-plain: 0-2; the ring of the
    /// shared real clips: mostly 6 and more.
    double faint_stddev_grey = 4.0;
};

/// How far each estimate is trusted over time (src/trust/motion_trust.hpp).
struct MotionTrustOptions {
    bool enabled = true;
    /// An estimator confidence at or above this counts as fully trusted
    /// when deciding which motion is the last trusted one (each method's
    /// confidence is a share of agreeing vectors, discounted: 0.5 is a clear
    /// majority).
    double full_confidence = 0.5;
    /// How far a motion may differ from the recent ones, in units of their
    /// running spread, before it loses trust: a step of k spreads keeps
    /// exp(-(k/this)^2 / 2) of the confidence.
    double consistency_spreads = 3.0;
    /// Floor of the spread, as a fraction of the frame diagonal: on a
    /// steady camera the spread is tiny and every real motion would be an
    /// outlier.
    double min_spread_fraction = 0.004;
    /// The spread before any step is seen (fraction of the diagonal).
    double initial_spread_fraction = 0.02;
    /// Running spread update per frame (exponential forgetting), with each
    /// step clipped at spread_clip times the current spread.
    double spread_rate = 0.15;
    double spread_clip = 2.5;
};

/// Do no harm: the correction eases to zero while the confidence is low
/// (src/trust/correction_easing.hpp).
struct CorrectionEasingOptions {
    bool enabled = true;
    /// Frames of the running mean of the confidence the gain follows.
    double memory_frames = 6.0;
    /// Mean confidence at or below `low`: no correction; at or above
    /// `high`: all of it; linear between. Real footage with a large moving
    /// object stays above 0.15 with every method (docs/reliability.md).
    double low = 0.05;
    double high = 0.125;
    /// Largest change of the gain per frame (1/frames from full to none).
    double max_step = 0.1;
};

struct StabilizerConfig {
    MethodKind method = MethodKind::KMeans;
    SmootherKind smoother = SmootherKind::Kalman;
    CompensationKind compensation = CompensationKind::FrameToFrame;
    ReferenceOptions reference;
    CorrectionLimits limits;
    /// Overrides harris's report_scale; translation keeps only the shift of
    /// the method's fit (factory).
    MotionModel motion_model = MotionModel::Rigid;
    /// Lock the view to a reference frame: the reference machinery of
    /// compensation=reference measures the path, the smoother is bypassed,
    /// and the correction undoes all motion since the reference (re-anchored
    /// only when the reference is lost).
    bool tripod = false;
    BorderOptions border;
    /// One CSV line per output frame (src/io/transform_log.hpp); empty: none.
    std::string transform_output;
    /// Apply a file written by transform_output instead of estimating; empty: estimate.
    std::string transform_input;
    TransformInputMode transform_input_mode = TransformInputMode::Correction;
    double analysis_scale = 0.5;  ///< estimation runs on frames scaled by this
    /// ... and at most this many pixels on the longer side (0: no cap), so
    /// that the cost of the estimate does not grow with the input size:
    /// 1920x1080 and 1280x720 are analysed at 480x270 (docs/performance.md).
    /// Motions are reported in full-resolution pixels either way.
    int analysis_max_px = 480;
    /// Threads of the stabilizer's own parallel loops (the warp, the
    /// downscale, block and tile searches): the calling thread plus
    /// threads - 1 workers it owns (0: one per core). OpenCV's internal loops
    /// run on OpenCV's process-wide pool, which the core never resizes. The
    /// output does not depend on it.
    int threads = 0;
    /// Frames the smoother may look ahead (and the element holds back).
    /// moving-average uses max(1, lookahead_frames): 1 is the deck's 3-frame
    /// boxcar. kalman with 0 is causal; with L > 0 it is a fixed-lag
    /// (Rauch-Tung-Striebel) smoother over the next L frames.
    int lookahead_frames = 0;
    int min_analysis_px = 32;  ///< smaller analysis frames are not estimated
    /// Estimates less confident than this are not trusted: the frame is taken
    /// as not moved (the path holds). A hard scene cut, a flash or motion
    /// beyond an estimator's reach give confidences near 0; real content with
    /// a large moving object stays above 0.1 with every method.
    double min_confidence = 0.1;
    KMeansFlowOptions kmeans;
    BlockMatchingOptions block;
    PhaseCorrelationOptions phase;
    HarrisOptions harris;
    AnisotropyOptions anisotropy;
    KalmanOptions kalman;
    BorderProbeOptions border_probe;
    MotionTrustOptions trust;
    CorrectionEasingOptions easing;
    PlannerOptions planner;
};

/// True when changing from a to b needs a new estimator/smoother (and so a
/// reset of the trajectory); false when b only retunes what a built.
bool needs_rebuild(const StabilizerConfig& a, const StabilizerConfig& b);

}  // namespace disstab
