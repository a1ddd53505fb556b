#include "estimators/rigid_fit.hpp"

#include <algorithm>
#include <cmath>

namespace disstab {

RigidTransform fit_rigid_least_squares(const Correspondences& c, const cv::Point2d& centre,
                                       const std::vector<double>& weights,
                                       const std::vector<int>& indices) {
    const std::size_t n = indices.empty() ? c.size() : indices.size();
    auto at = [&](std::size_t k) { return indices.empty() ? int(k) : indices[k]; };
    auto w_of = [&](int i) { return weights.empty() ? 1.0 : weights[i]; };

    double sw = 0;
    cv::Point2d mp(0, 0), mq(0, 0);
    for (std::size_t k = 0; k < n; ++k) {
        const int i = at(k);
        const double w = w_of(i);
        sw += w;
        mp += w * c.points[i];
        mq += w * (c.points[i] + c.flows[i]);
    }
    if (!(sw > 0)) return {};
    mp *= 1.0 / sw;
    mq *= 1.0 / sw;

    // The rotation maximising sum w <R a, b> over centred a_i, b_i has
    // tan(theta) = sum w (a x b) / sum w (a . b).
    double sdot = 0, scross = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const int i = at(k);
        const double w = w_of(i);
        const cv::Point2d a = c.points[i] - mp;
        const cv::Point2d b = c.points[i] + c.flows[i] - mq;
        sdot += w * (a.x * b.x + a.y * b.y);
        scross += w * (a.x * b.y - a.y * b.x);
    }
    const double theta = (sdot == 0 && scross == 0) ? 0.0 : std::atan2(scross, sdot);
    // q = R (p - c) + c + t must hold at the weighted means.
    const RigidTransform rot{0, 0, theta};
    const cv::Point2d rotated_mean = apply(rot, mp, centre);
    return {mq.x - rotated_mean.x, mq.y - rotated_mean.y, theta};
}

RigidMapping::RigidMapping(const RigidTransform& t, const cv::Point2d& centre)
    : t_(t), centre_(centre), cs_(std::cos(t.angle_rad)), sn_(std::sin(t.angle_rad)) {}

// The length by sqrt, not std::hypot: hypot's care against overflow and
// underflow is for magnitudes near 1e+-308, not for residuals of pixels,
// and glibc's took a third of the robust fits' instructions
// (docs/performance.md, issue 14). Each is within about an ulp of the
// exact length.
double RigidMapping::residual(const Correspondences& c, int i) const {
    const cv::Point2d d = c.points[i] + c.flows[i] - (*this)(c.points[i]);
    return std::sqrt(d.x * d.x + d.y * d.y);
}

double rigid_residual(const Correspondences& c, int i, const RigidTransform& t,
                      const cv::Point2d& centre) {
    return RigidMapping(t, centre).residual(c, i);
}

double median_of(std::vector<double> values) {
    if (values.empty()) return 0.0;
    const std::size_t mid = values.size() / 2;
    std::nth_element(values.begin(), values.begin() + mid, values.end());
    double m = values[mid];
    if (values.size() % 2 == 0) {
        m = 0.5 * (m + *std::max_element(values.begin(), values.begin() + mid));
    }
    return m;
}

RigidTransform fit_rigid_robust(const Correspondences& c, const cv::Point2d& centre,
                                const RigidTransform& initial, const std::vector<int>& indices,
                                int iterations, double min_scale_px, double max_scale_px) {
    const std::size_t n = indices.empty() ? c.size() : indices.size();
    auto at = [&](std::size_t k) { return indices.empty() ? int(k) : indices[k]; };
    RigidTransform t = initial;
    std::vector<double> weights(c.size(), 0.0);
    std::vector<double> residuals(n);
    for (int it = 0; it < iterations; ++it) {
        const RigidMapping map(t, centre);
        for (std::size_t k = 0; k < n; ++k) residuals[k] = map.residual(c, at(k));
        // 1.4826 * MAD estimates sigma for Gaussian residuals; 4.685 sigma is
        // Tukey's cut-off for 95% efficiency.
        const double sigma = std::clamp(1.4826 * median_of(residuals), min_scale_px,
                                        std::max(min_scale_px, max_scale_px));
        const double cutoff = 4.685 * sigma;
        double total = 0;
        for (std::size_t k = 0; k < n; ++k) {
            const double u = residuals[k] / cutoff;
            weights[at(k)] = u < 1.0 ? (1 - u * u) * (1 - u * u) : 0.0;
            total += weights[at(k)];
        }
        if (!(total > 0)) break;  // nothing agrees with t: keep it
        t = fit_rigid_least_squares(c, centre, weights, indices);
    }
    return t;
}

}  // namespace disstab
