#include "estimators/gap_statistic.hpp"

#include "estimators/kmeans_2d.hpp"

#include <algorithm>
#include <cmath>

namespace disstab {

namespace {

// cv::kmeans draws its initial centres from cv::theRNG(), the calling
// thread's generator. Seed it for repeatable results and put the caller's
// state back afterwards.
class ScopedRngSeed {
public:
    explicit ScopedRngSeed(std::uint64_t seed) : saved_(cv::theRNG().state) {
        cv::theRNG().state = seed;
    }
    ~ScopedRngSeed() { cv::theRNG().state = saved_; }

private:
    std::uint64_t saved_;
};

// Reference data uniform over a box: the data's bounding box, or a box
// aligned with its principal components (Tibshirani et al. section 3, (a)
// and (b)). (b) follows the shape of the data, so an elongated single
// cluster is not mistaken for two.
struct ReferenceBox {
    cv::Point2f mean{0, 0};
    cv::Matx22f axes = cv::Matx22f::eye();  // columns: box axes
    cv::Point2f lo{0, 0}, hi{0, 0};         // extent along the axes
};

ReferenceBox reference_box(const cv::Mat& data, GapReference kind) {
    ReferenceBox box;
    const int n = data.rows;
    if (kind == GapReference::PrincipalAxes) {
        cv::Point2f m(0, 0);
        for (int i = 0; i < n; ++i) m += cv::Point2f(data.at<float>(i, 0), data.at<float>(i, 1));
        m *= 1.0f / n;
        double sxx = 0, sxy = 0, syy = 0;
        for (int i = 0; i < n; ++i) {
            const double x = data.at<float>(i, 0) - m.x, y = data.at<float>(i, 1) - m.y;
            sxx += x * x;
            sxy += x * y;
            syy += y * y;
        }
        // Principal direction of a 2x2 covariance in closed form.
        const double phi = 0.5 * std::atan2(2 * sxy, sxx - syy);
        const float c = float(std::cos(phi)), s = float(std::sin(phi));
        box.mean = m;
        box.axes = cv::Matx22f(c, -s, s, c);
    }
    box.lo = {1e30f, 1e30f};
    box.hi = {-1e30f, -1e30f};
    for (int i = 0; i < n; ++i) {
        const cv::Vec2f d(data.at<float>(i, 0) - box.mean.x, data.at<float>(i, 1) - box.mean.y);
        const cv::Vec2f u = box.axes.t() * d;
        box.lo.x = std::min(box.lo.x, u[0]);
        box.lo.y = std::min(box.lo.y, u[1]);
        box.hi.x = std::max(box.hi.x, u[0]);
        box.hi.y = std::max(box.hi.y, u[1]);
    }
    return box;
}

void draw_reference(const ReferenceBox& box, cv::RNG& rng, cv::Mat& out) {
    for (int i = 0; i < out.rows; ++i) {
        const cv::Vec2f u(rng.uniform(box.lo.x, box.hi.x + 1e-6f),
                          rng.uniform(box.lo.y, box.hi.y + 1e-6f));
        const cv::Vec2f d = box.axes * u;
        out.at<float>(i, 0) = d[0] + box.mean.x;
        out.at<float>(i, 1) = d[1] + box.mean.y;
    }
}

// log W_k with a floor: a cluster of identical vectors has W = 0.
double log_dispersion(double w, int n) {
    return std::log(w + 1e-9 * n + 1e-12);
}

}  // namespace

double within_dispersion(const cv::Mat& data, int k, int attempts, cv::Mat& labels) {
    if (k <= 1) {
        labels = cv::Mat::zeros(data.rows, 1, CV_32S);
        cv::Mat mean;
        cv::reduce(data, mean, 0, cv::REDUCE_AVG);
        double w = 0;
        for (int i = 0; i < data.rows; ++i) {
            const double dx = data.at<float>(i, 0) - mean.at<float>(0);
            const double dy = data.at<float>(i, 1) - mean.at<float>(1);
            w += dx * dx + dy * dy;
        }
        return w;
    }
    // compactness is the sum of squared distances to the nearest centre,
    // which is W_k of eq. (2) (D_r / 2 n_r summed over clusters).
    // kmeans_2d: cv::kmeans(KMEANS_PP_CENTERS, EPS | COUNT 20, 1e-3), bit
    // for bit, without its per-dimension overhead.
    return kmeans_2d(data, k, attempts, 20, 1e-3, labels);
}

GapResult choose_cluster_count(const cv::Mat& data, const GapOptions& options) {
    GapResult result;
    const int n = data.rows;
    const int k_min = std::max(1, options.min_clusters);
    const int k_max = std::max(k_min, std::min(options.max_clusters, n / 2));
    result.clusters = k_min;
    if (n < 4 || k_max == k_min) return result;

    ScopedRngSeed seed(options.seed);
    cv::RNG rng(options.seed);
    const ReferenceBox box = reference_box(data, options.reference);
    const int b_count = std::max(1, options.reference_sets);
    std::vector<cv::Mat> refs(b_count);
    for (auto& r : refs) {
        r.create(n, 2, CV_32F);
        draw_reference(box, rng, r);
    }

    cv::Mat labels;
    // Evaluate Gap(k) incrementally and stop at the first k that the rule
    // accepts: real-time budget, and the answer is the same.
    double prev_gap = 0;
    for (int k = k_min; k <= k_max + 1; ++k) {
        if (k > k_max) {
            // No k in range satisfied the rule: the largest one.
            result.clusters = k_max;
            break;
        }
        const double log_w = log_dispersion(within_dispersion(data, k, 2, labels), n);
        double mean = 0, sq = 0;
        for (const auto& r : refs) {
            const double lw = log_dispersion(within_dispersion(r, k, 1, labels), n);
            mean += lw;
            sq += lw * lw;
        }
        mean /= b_count;
        const double sd = std::sqrt(std::max(0.0, sq / b_count - mean * mean));
        const double gap = mean - log_w;
        const double s = sd * std::sqrt(1.0 + 1.0 / b_count);
        result.gap.push_back(gap);
        result.s.push_back(s);
        if (k > k_min && prev_gap >= gap - s) {
            result.clusters = k - 1;
            break;
        }
        prev_gap = gap;
    }
    return result;
}

}  // namespace disstab
