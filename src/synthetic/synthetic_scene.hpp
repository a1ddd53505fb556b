// Synthetic shaky footage with known ground truth: a procedural texture seen
// by a camera that moves by known rigid transforms, with independently moving
// objects on top. Used by the tests, the benchmarks and the built-in demo
// clip, so none of them needs footage from outside the project.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/rigid_transform.hpp"

namespace disstab::synth {

/// A band-limited random texture (noise at several scales plus random
/// rectangles and discs, after vid.stab's tests/generate.c), CV_8UC1.
cv::Mat textured_image(cv::Size size, std::uint64_t seed);

/// The same texture idea in colour, CV_8UC3 (BGR).
cv::Mat textured_colour_image(cv::Size size, std::uint64_t seed);

/// An object moving across the frame independently of the camera.
struct MovingObject {
    cv::Rect2d rect_px;       ///< position in the first frame (frame coordinates)
    cv::Point2d velocity_px;  ///< per frame, in frame coordinates
    std::uint64_t texture_seed = 1;
};

/// A camera over a large textured plane. Frame n shows the plane through
/// camera_pose(n): a point p of the plane (plane coordinates, about the plane
/// centre) appears at apply(pose, p - plane_centre + frame_centre, frame_centre)
/// in frame n. Objects are drawn in frame coordinates afterwards.
class SyntheticScene {
public:
    SyntheticScene(cv::Size frame_size, std::uint64_t seed, bool colour = false,
                   double margin = 0.35);

    void add_object(const MovingObject& object);

    /// Render frame `index` for this camera pose (CV_8UC1, or CV_8UC3 BGR
    /// when colour). Deterministic.
    cv::Mat render(const RigidTransform& camera_pose, int index) const;

    cv::Size frame_size() const { return frame_size_; }

    /// Fraction of the frame covered by objects in frame `index`.
    double object_coverage(int index) const;

private:
    cv::Size frame_size_;
    bool colour_;
    cv::Mat plane_;
    std::vector<MovingObject> objects_;
    std::vector<cv::Mat> object_textures_;
};

/// The inter-frame motion between two camera poses of a scene: a point of
/// frame n-1 appears at apply(result, p, frame_centre) in frame n.
RigidTransform motion_between(const RigidTransform& pose_prev, const RigidTransform& pose_curr);

/// A shake profile: a smooth intended path plus band-limited jitter.
struct ShakeProfile {
    double jitter_px = 4.0;           ///< RMS of the translation jitter
    double jitter_deg = 0.5;          ///< RMS of the rotation jitter
    double correlation_frames = 1.5;  ///< jitter low-pass time constant
    cv::Point2d pan_px_per_frame{0.0, 0.0};
    int pan_start_frame = 0;  ///< the pan starts here (a velocity step)
    double sway_px = 0.0;     ///< amplitude of a slow horizontal sway (intended)
    double sway_period_frames = 120.0;
    std::uint64_t seed = 7;
    // Sinusoidal vibration on top of the jitter (a UAV's motors, a walker's
    // steps): part of the shake, not of the intended path. The default zero
    // amplitudes leave camera_path() as it was; the phases come from their
    // own generator seeded by `seed`, so the jitter does not change either.
    double vibration_hz = 0.0;           ///< frequency, Hz (at `fps`)
    cv::Point2d vibration_px{0.0, 0.0};  ///< amplitude per axis, px
    double vibration_deg = 0.0;          ///< rotation amplitude, degrees
    double fps = 30.0;                   ///< frame rate the frequency refers to
    // A sudden fast pan (a whip pan, or a yaw seen by the image): part of
    // the intended path. From whip_start_frame the velocity rises smoothly
    // to whip_px_per_frame over whip_ramp_frames, holds, and falls back to
    // zero over whip_ramp_frames, whip_frames after the start. A negative
    // start (the default) leaves the intended path as it was.
    int whip_start_frame = -1;
    cv::Point2d whip_px_per_frame{0.0, 0.0};
    int whip_frames = 16;
    int whip_ramp_frames = 3;
};

/// Camera poses of frames 0..count-1 for a profile (intended path with the
/// jitter on top), and the intended path alone: what a perfect stabilizer
/// would follow.
std::vector<RigidTransform> camera_path(const ShakeProfile& profile, int count);
std::vector<RigidTransform> intended_path(const ShakeProfile& profile, int count);

/// The vibration part of a profile alone, frames 0..count-1 (all identity
/// when its amplitudes are zero); camera_path() adds it to the jitter.
std::vector<RigidTransform> vibration_path(const ShakeProfile& profile, int count);

}  // namespace disstab::synth
