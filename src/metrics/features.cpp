#include "metrics/features.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "metrics/image.hpp"

namespace disstab::metrics {

namespace {

// Grey levels at or below this, over a 3x3 neighbourhood, count as the black
// fill of a warp border; keypoints within kBorderMarginPx (working
// resolution) of such areas are not used: the border edge moves with the
// correction, not with the scene, and descriptors straddling it are polluted.
constexpr int kBlackLevel = 12;
constexpr int kBorderMarginPx = 8;

// A singular value of an affine part outside this range is a RANSAC
// failure, not a real camera motion or correction.
constexpr double kMinPlausibleScale = 0.2;
constexpr double kMaxPlausibleScale = 5.0;
// The projective denominator at a frame corner must stay within this range.
constexpr double kMinCornerW = 0.5;
constexpr double kMaxCornerW = 2.0;
// Consecutive frames: scale and rotation limits of a plausible motion.
constexpr double kMinMotionScale = 0.5;
constexpr double kMaxMotionScale = 2.0;
constexpr double kMaxMotionRotationDeg = 45.0;
constexpr double kPi = 3.14159265358979323846;

// Candidates detected per kept keypoint (before the grid selection), and for
// ORB a FAST threshold below its default 20, so that low-contrast areas (a
// plain floor, a sky) still have candidates to compete for their cells.
constexpr int kCandidatesPerKept = 4;
constexpr int kOrbFastThreshold = 10;

cv::Matx33d to_3x3(const cv::Matx23d& a) {
    return {a(0, 0), a(0, 1), a(0, 2), a(1, 0), a(1, 1), a(1, 2), 0, 0, 1};
}

cv::Mat border_mask(const cv::Mat& grey) {
    cv::Mat black = grey <= kBlackLevel;
    // Isolated dark pixels are texture, not a border.
    cv::erode(black, black, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    if (cv::countNonZero(black) == 0) return {};
    const int k = 2 * kBorderMarginPx + 1;
    cv::dilate(black, black, cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
    cv::Mat mask;
    cv::bitwise_not(black, mask);
    return mask;
}

}  // namespace

const char* detector_name(Detector d) {
    return d == Detector::Orb ? "orb" : "sift";
}

Detector parse_detector(const std::string& name) {
    std::string n = name;
    std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
    if (n == "sift") return Detector::Sift;
    if (n == "orb") return Detector::Orb;
    throw std::invalid_argument("unknown detector '" + name + "' (sift or orb)");
}

FeatureMatcher::FeatureMatcher(const FeatureOptions& options) : options_(options) {
    if (options_.work_width < 32) throw std::invalid_argument("work width must be at least 32");
    if (!(options_.ratio > 0.0 && options_.ratio <= 1.0))
        throw std::invalid_argument("ratio must be in (0, 1]");
    if (options_.grid_cols < 1 || options_.grid_rows < 1)
        throw std::invalid_argument("grid must be at least 1x1");
    if (!(options_.ransac_px > 0.0) || !(options_.motion_ransac_px > 0.0))
        throw std::invalid_argument("RANSAC thresholds must be positive");
    if (options_.min_matches < 4) options_.min_matches = 4;
    if (options_.min_inliers < 4) options_.min_inliers = 4;
    if (options_.motion_models < 1) options_.motion_models = 1;
    if (options_.detector == Detector::Orb && options_.max_features <= 0)
        options_.max_features = 2000;
    const bool spread = options_.max_features > 0 && options_.grid_cols * options_.grid_rows > 1;
    if (options_.detector == Detector::Sift) {
        // Spread: the strongest kCandidatesPerKept x budget are candidates, the grid picks.
        detector_ = cv::SIFT::create(spread ? kCandidatesPerKept * options_.max_features
                                            : std::max(0, options_.max_features));
        matcher_ = cv::BFMatcher::create(cv::NORM_L2);
    } else {
        detector_ = spread ? cv::ORB::create(kCandidatesPerKept * options_.max_features, 1.2f, 8,
                                             31, 0, 2, cv::ORB::HARRIS_SCORE, 31, kOrbFastThreshold)
                           : cv::ORB::create(options_.max_features);
        matcher_ = cv::BFMatcher::create(cv::NORM_HAMMING);
    }
}

int FeatureMatcher::cell_of(const cv::Point2f& p, cv::Size size) const {
    const int cx = std::clamp(int(p.x * options_.grid_cols / std::max(1, size.width)), 0,
                              options_.grid_cols - 1);
    const int cy = std::clamp(int(p.y * options_.grid_rows / std::max(1, size.height)), 0,
                              options_.grid_rows - 1);
    return cy * options_.grid_cols + cx;
}

bool usable_transform(const cv::Matx33d& h, cv::Size size) {
    for (int i = 0; i < 9; ++i)
        if (!std::isfinite(h.val[i])) return false;
    if (std::abs(h(2, 2)) < 1e-12) return false;
    const cv::Matx33d m = h * (1.0 / h(2, 2));
    const cv::Matx22d a(m(0, 0), m(0, 1), m(1, 0), m(1, 1));
    const double det = cv::determinant(a);
    if (!(det > 0.0) || !std::isfinite(det)) return false;
    cv::Matx21d sv;
    cv::SVD::compute(a, sv, cv::SVD::NO_UV);
    for (int i = 0; i < 2; ++i)
        if (!(sv(i) > kMinPlausibleScale && sv(i) < kMaxPlausibleScale)) return false;
    if (!size.empty()) {
        const double xs[2] = {0.0, double(size.width - 1)}, ys[2] = {0.0, double(size.height - 1)};
        for (double x : xs)
            for (double y : ys) {
                const double w = m(2, 0) * x + m(2, 1) * y + 1.0;
                if (!(w >= kMinCornerW && w <= kMaxCornerW)) return false;
            }
    }
    return true;
}

bool plausible_motion(const cv::Matx33d& s, cv::Size size) {
    if (!usable_transform(s, size)) return false;
    const cv::Matx33d m = s * (1.0 / s(2, 2));
    const double scale = std::sqrt(m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0));
    if (!(scale >= kMinMotionScale && scale <= kMaxMotionScale)) return false;
    if (std::abs(std::atan2(m(1, 0), m(0, 0))) * 180.0 / kPi > kMaxMotionRotationDeg) return false;
    if (!size.empty()) {
        const cv::Point2d c(0.5 * (size.width - 1), 0.5 * (size.height - 1));
        const double w = m(2, 0) * c.x + m(2, 1) * c.y + 1.0;
        const cv::Point2d mc((m(0, 0) * c.x + m(0, 1) * c.y + m(0, 2)) / w,
                             (m(1, 0) * c.x + m(1, 1) * c.y + m(1, 2)) / w);
        if (!(cv::norm(mc - c) < std::hypot(size.width, size.height))) return false;
    }
    return true;
}

FrameFeatures FeatureMatcher::detect(const cv::Mat& frame) const {
    FrameFeatures f;
    f.size = frame.size();
    if (frame.empty()) return f;
    cv::Mat grey = to_grey(frame);
    if (grey.cols > options_.work_width) {
        f.scale = double(options_.work_width) / grey.cols;
        const int h = std::max(1, int(std::lround(grey.rows * f.scale)));
        cv::Mat small;
        cv::resize(grey, small, cv::Size(options_.work_width, h), 0, 0, cv::INTER_AREA);
        grey = small;
    }
    const cv::Mat mask = options_.mask_black_borders ? border_mask(grey) : cv::Mat();
    std::vector<cv::KeyPoint> keypoints;
    const int budget = options_.max_features;
    const int cells = options_.grid_cols * options_.grid_rows;
    if (budget > 0 && cells > 1) {
        // Spread over the grid: each cell keeps its strongest share first.
        // SIFT describes every candidate in the same pass (a second pass
        // would rebuild its scale space); ORB describes the kept ones only.
        const bool sift = options_.detector == Detector::Sift;
        std::vector<cv::KeyPoint> all;
        cv::Mat all_descriptors;
        if (sift)
            detector_->detectAndCompute(grey, mask, all, all_descriptors);
        else
            detector_->detect(grey, all, mask);
        std::vector<int> order(all.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = int(i);
        std::stable_sort(order.begin(), order.end(),
                         [&](int a, int b) { return all[a].response > all[b].response; });
        const int per_cell = std::max(1, budget / cells);
        std::vector<int> taken(cells, 0), kept, rest;
        for (int i : order) {
            int& n = taken[cell_of(all[i].pt, grey.size())];
            if (n < per_cell && int(kept.size()) < budget) {
                kept.push_back(i);
                ++n;
            } else {
                rest.push_back(i);
            }
        }
        for (int i : rest) {
            if (int(kept.size()) >= budget) break;
            kept.push_back(i);
        }
        keypoints.reserve(kept.size());
        for (int i : kept) keypoints.push_back(all[i]);
        if (sift) {
            f.descriptors.create(int(kept.size()), all_descriptors.cols, all_descriptors.type());
            for (std::size_t r = 0; r < kept.size(); ++r)
                all_descriptors.row(kept[r]).copyTo(f.descriptors.row(int(r)));
        } else {
            detector_->compute(grey, keypoints, f.descriptors);
        }
    } else {
        detector_->detectAndCompute(grey, mask, keypoints, f.descriptors);
    }
    // Working pixel centres back to full-resolution pixel centres.
    const double sx = double(f.size.width) / grey.cols, sy = double(f.size.height) / grey.rows;
    f.points.reserve(keypoints.size());
    for (const auto& k : keypoints)
        f.points.emplace_back(float((k.pt.x + 0.5) * sx - 0.5), float((k.pt.y + 0.5) * sy - 0.5));
    return f;
}

void FeatureMatcher::match(const FrameFeatures& from, const FrameFeatures& to,
                           std::vector<cv::Point2f>& src, std::vector<cv::Point2f>& dst) const {
    src.clear();
    dst.clear();
    if (from.descriptors.rows < 2 || to.descriptors.rows < 2) return;
    std::vector<std::vector<cv::DMatch>> knn;
    matcher_->knnMatch(from.descriptors, to.descriptors, knn, 2);
    for (const auto& m : knn) {
        if (m.size() < 2) continue;
        if (m[0].distance < options_.ratio * m[1].distance) {
            src.push_back(from.points[m[0].queryIdx]);
            dst.push_back(to.points[m[0].trainIdx]);
        }
    }
}

Fit FeatureMatcher::homography(const FrameFeatures& from, const FrameFeatures& to) const {
    Fit fit;
    std::vector<cv::Point2f> src, dst;
    match(from, to, src, dst);
    fit.matches = int(src.size());
    if (fit.matches < options_.min_matches) return fit;
    cv::Mat inliers;
    const double threshold = options_.ransac_px / std::min(from.scale, to.scale);
    cv::Mat h = cv::findHomography(src, dst, cv::RANSAC, threshold, inliers, 2000, 0.995);
    if (h.empty()) return fit;
    fit.inliers = cv::countNonZero(inliers);
    const cv::Matx33d hm = h;
    if (fit.inliers < 4 || !usable_transform(hm, from.size)) return fit;
    fit.h = hm * (1.0 / hm(2, 2));
    std::vector<char> seen(options_.grid_cols * options_.grid_rows, 0);
    for (int i = 0; i < fit.matches; ++i)
        if (inliers.at<uchar>(i) && !seen[cell_of(dst[i], to.size)]++) ++fit.cells;
    fit.ok = true;
    return fit;
}

Fit FeatureMatcher::similarity(const FrameFeatures& from, const FrameFeatures& to) const {
    Fit fit;
    std::vector<cv::Point2f> src, dst;
    match(from, to, src, dst);
    fit.matches = int(src.size());
    if (fit.matches < options_.min_matches) return fit;
    cv::Mat inliers;
    const double threshold = options_.ransac_px / std::min(from.scale, to.scale);
    cv::Mat a = cv::estimateAffinePartial2D(src, dst, inliers, cv::RANSAC, threshold, 2000, 0.995);
    if (a.empty()) return fit;
    fit.inliers = cv::countNonZero(inliers);
    const cv::Matx33d hm = to_3x3(cv::Matx23d(a));
    if (fit.inliers < 3 || !usable_transform(hm, {})) return fit;
    fit.h = hm;
    fit.ok = true;
    return fit;
}

namespace {

// Least-squares similarity (x' = a x - b y + tx, y' = b x + a y + ty) of
// the matches `idx`; false when degenerate.
bool fit_similarity_ls(const std::vector<cv::Point2f>& src, const std::vector<cv::Point2f>& dst,
                       const std::vector<int>& idx, cv::Matx33d& h) {
    if (idx.size() < 2) return false;
    cv::Mat a(int(2 * idx.size()), 4, CV_64F), b(int(2 * idx.size()), 1, CV_64F);
    for (std::size_t k = 0; k < idx.size(); ++k) {
        const cv::Point2f p = src[idx[k]], q = dst[idx[k]];
        double* r0 = a.ptr<double>(int(2 * k));
        double* r1 = a.ptr<double>(int(2 * k + 1));
        r0[0] = p.x, r0[1] = -p.y, r0[2] = 1, r0[3] = 0;
        r1[0] = p.y, r1[1] = p.x, r1[2] = 0, r1[3] = 1;
        b.at<double>(int(2 * k)) = q.x;
        b.at<double>(int(2 * k + 1)) = q.y;
    }
    cv::Mat x;
    if (!cv::solve(a, b, x, cv::DECOMP_SVD)) return false;
    const double ca = x.at<double>(0), sb = x.at<double>(1);
    h = cv::Matx33d(ca, -sb, x.at<double>(2), sb, ca, x.at<double>(3), 0, 0, 1);
    for (int i = 0; i < 9; ++i)
        if (!std::isfinite(h.val[i])) return false;
    return true;
}

double residual(const cv::Matx33d& h, const cv::Point2f& p, const cv::Point2f& q) {
    const double x = h(0, 0) * p.x + h(0, 1) * p.y + h(0, 2);
    const double y = h(1, 0) * p.x + h(1, 1) * p.y + h(1, 2);
    return std::hypot(x - q.x, y - q.y);
}

}  // namespace

Fit FeatureMatcher::motion(const FrameFeatures& from, const FrameFeatures& to,
                           const std::vector<char>* previous_cells) const {
    Fit best;
    best.h = cv::Matx33d::eye();
    std::vector<cv::Point2f> src, dst;
    match(from, to, src, dst);
    best.matches = int(src.size());
    if (best.matches < options_.min_matches) return best;
    const double threshold = options_.motion_ransac_px / std::min(from.scale, to.scale);
    const int cells = options_.grid_cols * options_.grid_rows;
    const int n = int(src.size());

    // 1. Candidate motions: sequential RANSAC, each on what the previous left,
    // at half the threshold: a moving object that moves by about the
    // threshold would otherwise merge with the background into one
    // compromise candidate.
    const double tight = 0.5 * threshold;
    std::vector<cv::Matx33d> models;
    std::vector<int> pool(n);
    for (int i = 0; i < n; ++i) pool[i] = i;
    for (int k = 0; k < options_.motion_models && int(pool.size()) >= options_.min_inliers; ++k) {
        std::vector<cv::Point2f> ps, pd;
        ps.reserve(pool.size());
        pd.reserve(pool.size());
        for (int i : pool) {
            ps.push_back(src[i]);
            pd.push_back(dst[i]);
        }
        cv::Mat inliers;
        const cv::Mat a =
            cv::estimateAffinePartial2D(ps, pd, inliers, cv::RANSAC, tight, 2000, 0.995, 10);
        if (a.empty()) break;
        if (cv::countNonZero(inliers) < options_.min_inliers) break;
        models.push_back(to_3x3(cv::Matx23d(a)));
        std::vector<int> left;
        for (std::size_t j = 0; j < pool.size(); ++j)
            if (!inliers.at<uchar>(int(j))) left.push_back(pool[j]);
        pool.swap(left);
    }
    best.candidates = int(models.size());
    if (models.empty()) return best;

    // 2. Each match goes to the candidate that explains it best (within the
    // threshold); each grid cell goes to the candidate holding most of its
    // matches. A candidate's score is the number of cells it wins, plus half
    // a cell for each won cell that the camera motion also held in the
    // previous pair: the background is where it was, a moving object has
    // moved on. The majority by area, and persistent in time.
    const int m = int(models.size());
    std::vector<int> owner(n, -1);
    for (int i = 0; i < n; ++i) {
        double r_best = threshold;
        for (int c = 0; c < m; ++c) {
            const double r = residual(models[c], src[i], dst[i]);
            if (r <= r_best) {
                r_best = r;
                owner[i] = c;
            }
        }
    }
    std::vector<int> votes(std::size_t(cells) * m, 0);
    for (int i = 0; i < n; ++i)
        if (owner[i] >= 0) ++votes[std::size_t(cell_of(dst[i], to.size)) * m + owner[i]];
    std::vector<int> cell_winner(cells, -1);
    std::vector<double> score(m, 0.0);
    std::vector<int> won(m, 0);
    const bool use_previous = previous_cells && int(previous_cells->size()) == cells;
    for (int cell = 0; cell < cells; ++cell) {
        int w = -1, top = 0;
        bool tie = false;
        for (int c = 0; c < m; ++c) {
            const int v = votes[std::size_t(cell) * m + c];
            if (v > top) {
                top = v, w = c, tie = false;
            } else if (v == top && v > 0) {
                tie = true;
            }
        }
        if (w < 0 || tie) continue;
        cell_winner[cell] = w;
        ++won[w];
        score[w] += 1.0 + (use_previous && (*previous_cells)[cell] ? 0.5 : 0.0);
    }
    int chosen = 0;
    for (int c = 1; c < m; ++c) {
        const auto count = [&](int k) { return int(std::count(owner.begin(), owner.end(), k)); };
        if (score[c] > score[chosen] || (score[c] == score[chosen] && count(c) > count(chosen)))
            chosen = c;
    }

    // 3. Refit on the chosen candidate's matches in the cells it won (matches
    // on the edge of a moving object, in cells the object holds, are left
    // out), dropping residuals beyond 3 robust sigmas, least squares.
    std::vector<int> idx;
    for (int i = 0; i < n; ++i)
        if (owner[i] == chosen && cell_winner[cell_of(dst[i], to.size)] == chosen) idx.push_back(i);
    if (int(idx.size()) < options_.min_inliers) {
        idx.clear();
        for (int i = 0; i < n; ++i)
            if (owner[i] == chosen) idx.push_back(i);
    }
    cv::Matx33d h = models[chosen];
    for (int pass = 0; pass < 2; ++pass) {
        cv::Matx33d refit;
        if (int(idx.size()) < options_.min_inliers || !fit_similarity_ls(src, dst, idx, refit))
            break;
        h = refit;
        std::vector<double> r;
        r.reserve(idx.size());
        for (int i : idx) r.push_back(residual(h, src[i], dst[i]));
        std::vector<double> sorted = r;
        std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
        const double cut = std::max(3.0 * 1.4826 * sorted[sorted.size() / 2], 0.25 / to.scale);
        std::vector<int> keep;
        for (std::size_t k = 0; k < idx.size(); ++k)
            if (r[k] <= cut) keep.push_back(idx[k]);
        if (keep.size() == idx.size()) break;
        idx.swap(keep);
    }
    best.h = h;
    best.inliers = int(idx.size());
    best.cells = won[chosen];
    best.cell_mask.assign(cells, 0);
    for (int cell = 0; cell < cells; ++cell) best.cell_mask[cell] = cell_winner[cell] == chosen;
    if (best.inliers < options_.min_inliers || !plausible_motion(best.h, from.size)) {
        best.h = cv::Matx33d::eye();
        best.cell_mask.clear();
        return best;
    }
    best.ok = true;
    return best;
}

}  // namespace disstab::metrics
