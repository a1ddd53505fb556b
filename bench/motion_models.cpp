// motion-models: how much of a real clip's frame-to-frame motion a rigid
// transform (what every disstab method corrects: translation and rotation)
// or a similarity (with scale) cannot represent, and how much of it an
// affine or a homography would. Issue 12 asks for richer motion models
// "where the scene needs it (heavy roll, wide angle)", shown to help on real
// footage first; this measures the most they could help.
//
// For each pair of consecutive frames: SIFT keypoints at a working width,
// Lowe's ratio test (0.7), a homography by RANSAC (2 working px) for the
// scene's dominant plane, then on its inliers a similarity and an affine by
// robust least squares (LMedS) and the rigid part of the similarity (its
// scale set to 1). Each model's RMS point residual on those same points, in
// full-resolution pixels, is what it leaves of that pair's motion: the
// difference to the homography's is the most a richer model could take out
// (feature noise is common to all four). Per clip, the median and the 90th
// percentile over the pairs. Last, the scale shake: the part of the
// similarity's scale that a rigid correction leaves and a viewer sees as
// shake (the same +-15-frame high-pass as docs/metrics.md's residual
// jitter, at the half-diagonal).
//
// usage: motion-models [--frames N] [--work-width W] VIDEO...
// One markdown row per video on stdout.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace {

cv::Point2d apply(const cv::Matx33d& m, cv::Point2d p) {
    const cv::Vec3d q = m * cv::Vec3d(p.x, p.y, 1.0);
    return {q[0] / q[2], q[1] / q[2]};
}

struct Pair {
    bool ok = false;
    cv::Matx33d h, s, a, r;  // homography, similarity, affine, rigid: frame t-1 -> t (full-res px)
    int inliers = 0;
    double rms[4] = {0, 0, 0, 0};  // point residual RMS of rigid, similarity, affine, homography
};

double point_rms(const cv::Matx33d& m, const std::vector<cv::Point2f>& src,
                 const std::vector<cv::Point2f>& dst) {
    double ss = 0;
    for (std::size_t i = 0; i < src.size(); ++i) {
        const cv::Point2d d = apply(m, cv::Point2d(src[i])) - cv::Point2d(dst[i]);
        ss += d.dot(d);
    }
    return std::sqrt(ss / double(src.size()));
}

cv::Matx33d to33(const cv::Mat& m23) {
    cv::Matx33d r = cv::Matx33d::eye();
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 3; ++j) r(i, j) = m23.at<double>(i, j);
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    int max_frames = 0, work_width = 640;
    std::vector<std::string> videos;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--frames" && i + 1 < argc)
            max_frames = std::atoi(argv[++i]);
        else if (a == "--work-width" && i + 1 < argc)
            work_width = std::atoi(argv[++i]);
        else if (a == "-h" || a == "--help") {
            std::printf("usage: motion-models [--frames N] [--work-width W] VIDEO...\n");
            return 0;
        } else
            videos.push_back(a);
    }
    if (videos.empty()) {
        std::fprintf(stderr, "motion-models: no video given\n");
        return 2;
    }
    std::printf(
        "| clip | pairs fitted | rigid px | similarity px | affine px | homography px | pairs "
        "where the rigid fit leaves 0.5 px more | scale shake px |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|\n");
    auto sift = cv::SIFT::create(1000);
    cv::BFMatcher matcher(cv::NORM_L2);
    for (const std::string& path : videos) {
        cv::VideoCapture cap(path);
        if (!cap.isOpened()) {
            std::fprintf(stderr, "motion-models: cannot open %s\n", path.c_str());
            return 1;
        }
        cv::Mat frame, grey, small;
        std::vector<cv::KeyPoint> prev_kp;
        cv::Mat prev_desc;
        std::vector<Pair> pairs;
        cv::Size size;
        double scale = 1.0;
        for (int t = 0; cap.read(frame) && (max_frames <= 0 || t < max_frames); ++t) {
            size = frame.size();
            cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
            scale = frame.cols > work_width ? double(work_width) / frame.cols : 1.0;
            if (scale < 1.0)
                cv::resize(grey, small, cv::Size(), scale, scale, cv::INTER_AREA);
            else
                small = grey;
            std::vector<cv::KeyPoint> kp;
            cv::Mat desc;
            sift->detectAndCompute(small, cv::noArray(), kp, desc);
            if (t > 0) {
                Pair p;
                std::vector<cv::Point2f> src, dst;
                if (!prev_desc.empty() && !desc.empty()) {
                    std::vector<std::vector<cv::DMatch>> knn;
                    matcher.knnMatch(prev_desc, desc, knn, 2);
                    for (const auto& m : knn)
                        if (m.size() == 2 && m[0].distance < 0.7f * m[1].distance) {
                            src.push_back(prev_kp[std::size_t(m[0].queryIdx)].pt * (1.0 / scale));
                            dst.push_back(kp[std::size_t(m[0].trainIdx)].pt * (1.0 / scale));
                        }
                }
                if (src.size() >= 12) {
                    std::vector<unsigned char> mask;
                    const cv::Mat h = cv::findHomography(src, dst, cv::RANSAC, 2.0 / scale, mask);
                    std::vector<cv::Point2f> is, id;
                    for (std::size_t i = 0; i < mask.size(); ++i)
                        if (mask[i]) is.push_back(src[i]), id.push_back(dst[i]);
                    if (!h.empty() && is.size() >= 12) {
                        // Least squares on the homography's inliers: the best
                        // each model does on the same points.
                        const cv::Mat s =
                            cv::estimateAffinePartial2D(is, id, cv::noArray(), cv::LMEDS);
                        const cv::Mat a = cv::estimateAffine2D(is, id, cv::noArray(), cv::LMEDS);
                        if (!s.empty() && !a.empty()) {
                            p.ok = true;
                            p.h = cv::Matx33d(h);
                            p.s = to33(s);
                            p.a = to33(a);
                            // The rigid part: the similarity without its scale.
                            const double k = std::hypot(p.s(0, 0), p.s(1, 0));
                            p.r = p.s;
                            for (int i = 0; i < 2; ++i)
                                for (int j = 0; j < 2; ++j) p.r(i, j) /= k;
                            p.rms[0] = point_rms(p.r, is, id);
                            p.rms[1] = point_rms(p.s, is, id);
                            p.rms[2] = point_rms(p.a, is, id);
                            p.rms[3] = point_rms(p.h, is, id);
                            p.inliers = int(is.size());
                        }
                    }
                }
                pairs.push_back(p);
            }
            prev_kp = std::move(kp);
            prev_desc = desc.clone();
        }
        // Per model, the median and the 90th percentile over the fitted
        // pairs of the point residual RMS; and the share of pairs where the
        // rigid fit leaves over 0.5 px more than the homography.
        std::vector<double> r[4];
        int fitted = 0, rigid_worse = 0;
        for (const Pair& p : pairs) {
            if (!p.ok) continue;
            ++fitted;
            for (int m = 0; m < 4; ++m) r[m].push_back(p.rms[m]);
            if (p.rms[0] - p.rms[3] > 0.5) ++rigid_worse;
        }
        auto quantile = [](std::vector<double> v, double q) {
            if (v.empty()) return double(NAN);
            std::sort(v.begin(), v.end());
            return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
        };
        // The scale shake a rigid correction cannot take out: the +-15-frame
        // high-pass of the similarity's accumulated log scale (a steady zoom,
        // walking or driving forward, passes the filter), in pixels at the
        // frame's half-diagonal.
        std::vector<double> log_scale;
        double acc = 0;
        for (const Pair& p : pairs) {
            if (p.ok) acc += std::log(std::hypot(p.s(0, 0), p.s(1, 0)));
            log_scale.push_back(acc);
        }
        double ss = 0;
        int count = 0;
        const int radius = 15, n = int(log_scale.size());
        for (int t = radius; t + radius < n; ++t) {
            double mean = 0;
            for (int j = -radius; j <= radius; ++j) mean += log_scale[std::size_t(t + j)];
            const double e = log_scale[std::size_t(t)] - mean / (2 * radius + 1);
            ss += e * e;
            ++count;
        }
        const double scale_shake_px =
            count ? std::sqrt(ss / count) * 0.5 * std::hypot(size.width, size.height) : double(NAN);
        const std::string name = path.substr(path.find_last_of('/') + 1);
        std::printf("| %s | %d / %zu |", name.c_str(), fitted, pairs.size());
        for (int m = 0; m < 4; ++m)
            std::printf(" %.2f / %.2f |", quantile(r[m], 0.5), quantile(r[m], 0.9));
        std::printf(" %.0f%% | %.2f |\n", fitted ? 100.0 * rigid_worse / fitted : 0.0,
                    scale_shake_px);
        std::fflush(stdout);
    }
    return 0;
}
