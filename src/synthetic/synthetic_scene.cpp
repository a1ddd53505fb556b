#include "synthetic/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace disstab::synth {

cv::Mat textured_image(cv::Size size, std::uint64_t seed) {
    cv::RNG rng(seed);
    cv::Mat acc = cv::Mat::zeros(size, CV_32F);
    // Noise at several scales: coarse blobs for the large-motion levels of a
    // pyramid, fine grain for sub-pixel accuracy.
    const int cells[] = {64, 24, 8, 3};
    const float weights[] = {0.35f, 0.3f, 0.2f, 0.15f};
    for (int o = 0; o < 4; ++o) {
        cv::Mat small(std::max(2, size.height / cells[o]), std::max(2, size.width / cells[o]),
                      CV_32F);
        rng.fill(small, cv::RNG::UNIFORM, 0.0, 1.0);
        cv::Mat big;
        cv::resize(small, big, size, 0, 0, cv::INTER_CUBIC);
        acc += weights[o] * big;
    }
    cv::Mat img;
    acc.convertTo(img, CV_8U, 255.0, 0.0);
    // Rectangles and discs give edges and corners (vid.stab tests/generate.c).
    const int shapes = std::max(20, size.area() / 6000);
    for (int i = 0; i < shapes; ++i) {
        const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
        const int r = rng.uniform(4, std::max(6, std::min(size.width, size.height) / 10));
        const cv::Scalar grey(rng.uniform(20, 235));
        if (i % 2)
            cv::rectangle(img, c, c + cv::Point(r, rng.uniform(4, r + 5)), grey, cv::FILLED);
        else
            cv::circle(img, c, r / 2, grey, cv::FILLED, cv::LINE_AA);
    }
    // Band-limit it so that bilinear warps of it are faithful.
    cv::GaussianBlur(img, img, cv::Size(0, 0), 0.8);
    return img;
}

cv::Mat textured_colour_image(cv::Size size, std::uint64_t seed) {
    const cv::Mat luma = textured_image(size, seed);
    cv::Mat tint[3];
    for (int c = 0; c < 3; ++c) {
        cv::Mat t =
            textured_image(cv::Size(std::max(2, size.width / 16), std::max(2, size.height / 16)),
                           seed * 31 + c + 1);
        cv::resize(t, tint[c], size, 0, 0, cv::INTER_LINEAR);
    }
    cv::Mat planes[3];
    for (int c = 0; c < 3; ++c) cv::addWeighted(luma, 0.75, tint[c], 0.25, 0.0, planes[c]);
    cv::Mat out;
    cv::merge(planes, 3, out);
    return out;
}

SyntheticScene::SyntheticScene(cv::Size frame_size, std::uint64_t seed, bool colour, double margin)
    : frame_size_(frame_size), colour_(colour) {
    const cv::Size plane_size(int(frame_size.width * (1 + 2 * margin)),
                              int(frame_size.height * (1 + 2 * margin)));
    plane_ = colour ? textured_colour_image(plane_size, seed) : textured_image(plane_size, seed);
}

void SyntheticScene::add_object(const MovingObject& object) {
    objects_.push_back(object);
    const cv::Size size(std::max(2, int(std::ceil(object.rect_px.width))),
                        std::max(2, int(std::ceil(object.rect_px.height))));
    cv::Mat tex = colour_ ? textured_colour_image(size, object.texture_seed)
                          : textured_image(size, object.texture_seed);
    object_textures_.push_back(tex);
}

static cv::Rect object_rect(const MovingObject& o, int index) {
    return cv::Rect(int(std::lround(o.rect_px.x + o.velocity_px.x * index)),
                    int(std::lround(o.rect_px.y + o.velocity_px.y * index)),
                    int(std::ceil(o.rect_px.width)), int(std::ceil(o.rect_px.height)));
}

cv::Mat SyntheticScene::render(const RigidTransform& camera_pose, int index) const {
    // Frame point q shows plane point inverse(pose)(q) shifted from frame to
    // plane coordinates.
    const cv::Point2d fc = frame_centre(frame_size_);
    const cv::Point2d pc = frame_centre(plane_.size());
    cv::Matx23d m = to_matrix(inverse(camera_pose), fc);
    m(0, 2) += pc.x - fc.x;
    m(1, 2) += pc.y - fc.y;
    cv::Mat frame;
    cv::warpAffine(plane_, frame, cv::Mat(m), frame_size_, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REFLECT);
    const cv::Rect bounds(cv::Point(0, 0), frame_size_);
    for (std::size_t i = 0; i < objects_.size(); ++i) {
        const cv::Rect r = object_rect(objects_[i], index);
        const cv::Rect visible = r & bounds;
        if (visible.empty()) continue;
        object_textures_[i](visible - r.tl()).copyTo(frame(visible));
    }
    return frame;
}

double SyntheticScene::object_coverage(int index) const {
    const cv::Rect bounds(cv::Point(0, 0), frame_size_);
    cv::Mat mask = cv::Mat::zeros(frame_size_, CV_8U);
    for (const auto& o : objects_) {
        const cv::Rect visible = object_rect(o, index) & bounds;
        if (!visible.empty()) mask(visible).setTo(1);
    }
    return double(cv::countNonZero(mask)) / frame_size_.area();
}

RigidTransform motion_between(const RigidTransform& pose_prev, const RigidTransform& pose_curr) {
    return compose(pose_curr, inverse(pose_prev));
}

static std::vector<double> correlated_noise(cv::RNG& rng, int count, double rms, double tau) {
    // First-order autoregressive noise with stationary RMS `rms` and time
    // constant tau frames.
    const double a = tau > 0 ? std::exp(-1.0 / tau) : 0.0;
    const double k = std::sqrt(1 - a * a);
    std::vector<double> v(count);
    double x = rng.gaussian(rms);
    for (int i = 0; i < count; ++i) {
        v[i] = x;
        x = a * x + k * rng.gaussian(rms);
    }
    return v;
}

// Velocity profile of the whip pan at frame i (0..1 of its peak): a raised
// cosine up over `ramp` frames, flat, a raised cosine down, zero outside.
static double whip_speed(const ShakeProfile& p, int i) {
    if (p.whip_start_frame < 0) return 0.0;
    const double t = i - p.whip_start_frame;
    const double ramp = std::max(1, p.whip_ramp_frames);
    const double len = std::max(double(p.whip_frames), 2 * ramp);
    if (t <= 0 || t >= len) return 0.0;
    if (t < ramp) return 0.5 - 0.5 * std::cos(M_PI * t / ramp);
    if (t > len - ramp) return 0.5 - 0.5 * std::cos(M_PI * (len - t) / ramp);
    return 1.0;
}

std::vector<RigidTransform> intended_path(const ShakeProfile& profile, int count) {
    std::vector<RigidTransform> path(count);
    cv::Point2d whip(0.0, 0.0);
    for (int i = 0; i < count; ++i) {
        const double t = std::max(0, i - profile.pan_start_frame);
        const double sway =
            profile.sway_px * std::sin(2 * M_PI * i / std::max(1.0, profile.sway_period_frames));
        whip += whip_speed(profile, i) * profile.whip_px_per_frame;
        path[i] = {profile.pan_px_per_frame.x * t + sway + whip.x,
                   profile.pan_px_per_frame.y * t + whip.y, 0.0};
    }
    return path;
}

std::vector<RigidTransform> vibration_path(const ShakeProfile& profile, int count) {
    std::vector<RigidTransform> v(std::max(0, count));
    if (profile.vibration_px.x == 0.0 && profile.vibration_px.y == 0.0 &&
        profile.vibration_deg == 0.0)
        return v;
    // Own generator: the jitter's sequence stays that of the seed alone.
    cv::RNG rng(profile.seed ^ 0x9E3779B97F4A7C15ull);
    const double phase_x = rng.uniform(0.0, 2 * M_PI);
    const double phase_y = rng.uniform(0.0, 2 * M_PI);
    const double phase_a = rng.uniform(0.0, 2 * M_PI);
    const double w = 2 * M_PI * profile.vibration_hz / (profile.fps > 0 ? profile.fps : 30.0);
    for (int i = 0; i < count; ++i) {
        v[i].dx_px = profile.vibration_px.x * std::sin(w * i + phase_x);
        v[i].dy_px = profile.vibration_px.y * std::sin(w * i + phase_y);
        v[i].angle_rad = rad_from_deg(profile.vibration_deg) * std::sin(w * i + phase_a);
    }
    return v;
}

std::vector<RigidTransform> camera_path(const ShakeProfile& profile, int count) {
    cv::RNG rng(profile.seed);
    const auto jx = correlated_noise(rng, count, profile.jitter_px, profile.correlation_frames);
    const auto jy = correlated_noise(rng, count, profile.jitter_px, profile.correlation_frames);
    const auto ja =
        correlated_noise(rng, count, rad_from_deg(profile.jitter_deg), profile.correlation_frames);
    std::vector<RigidTransform> path = intended_path(profile, count);
    for (int i = 0; i < count; ++i) {
        path[i].dx_px += jx[i];
        path[i].dy_px += jy[i];
        path[i].angle_rad += ja[i];
    }
    const auto vib = vibration_path(profile, count);
    for (int i = 0; i < count; ++i) {
        path[i].dx_px += vib[i].dx_px;
        path[i].dy_px += vib[i].dy_px;
        path[i].angle_rad += vib[i].angle_rad;
    }
    return path;
}

}  // namespace disstab::synth
