#include "plan/path_qp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace disstab {

namespace {

constexpr int kBand = 3;  // the highest difference order: the Hessian's bandwidth

// A symmetric banded matrix: a[d][i] = H(i, i + d), d = 0..kBand.
struct Banded {
    explicit Banded(int n) : n(n) {
        for (auto& v : a) v.assign(std::size_t(n), 0.0);
    }
    double at(int i, int j) const {
        if (i > j) std::swap(i, j);
        return j - i <= kBand ? a[std::size_t(j - i)][std::size_t(i)] : 0.0;
    }
    int n;
    std::array<std::vector<double>, kBand + 1> a;
};

// (D^order p)_k = sum_i c_i p_{k-order+i}, binomial coefficients with alternating signs.
std::array<double, kBand + 1> difference(int order) {
    static const double c[4][4] = {{1, 0, 0, 0}, {-1, 1, 0, 0}, {1, -2, 1, 0}, {-1, 3, -3, 1}};
    return {c[order][0], c[order][1], c[order][2], c[order][3]};
}

// H and the linear term g of 1/2 p'Hp + g'p (the objective times 1/2... the
// factor 2 is common to every term and dropped).
void build(const PathProblem& pb, Banded& h, std::vector<double>& g) {
    const int n = h.n;
    const int past = int(std::min<std::size_t>(pb.history.size(), kBand));
    auto history_at = [&](int k) {  // k < 0: k = -1 the newest committed value
        return pb.history[pb.history.size() + std::size_t(k)];
    };
    for (int k = 0; k < n; ++k) {
        const auto& fs = pb.weights.follow_scale;
        const double f =
            pb.weights.follow * (std::size_t(k) < fs.size() ? fs[std::size_t(k)] : 1.0);
        h.a[0][std::size_t(k)] += f;
        g[std::size_t(k)] -= f * pb.ref[std::size_t(k)];
    }
    const double w[4] = {0, pb.weights.velocity, pb.weights.acceleration, pb.weights.jerk};
    for (int order = 1; order <= kBand; ++order) {
        if (!(w[order] > 0)) continue;
        const auto c = difference(order);
        // Rows k = first..n-1, the stencil covering p_{k-order} .. p_k; only
        // rows that reach known values (history) or stay inside the window.
        for (int k = std::max(0, order - past); k < n + 0; ++k) {
            if (k - order < -past) continue;
            double fixed = 0.0;
            for (int i = 0; i <= order; ++i) {
                const int j = k - order + i;
                if (j < 0) fixed += c[std::size_t(i)] * history_at(j);
            }
            const auto& scale = pb.weights.acceleration_scale;
            const double wk = order == 2 && std::size_t(k) < scale.size()
                                  ? w[order] * scale[std::size_t(k)]
                                  : w[order];
            for (int i = 0; i <= order; ++i) {
                const int j = k - order + i;
                if (j < 0) continue;
                g[std::size_t(j)] += wk * c[std::size_t(i)] * fixed;
                for (int l = i; l <= order; ++l) {
                    const int m = k - order + l;
                    if (m < 0) continue;
                    h.a[std::size_t(m - j)][std::size_t(j)] +=
                        wk * c[std::size_t(i)] * c[std::size_t(l)];
                }
            }
        }
    }
}

// Solve H_FF x_F = rhs for the free indices F (increasing) by a banded
// Cholesky factorisation: H_FF has bandwidth <= kBand in F's numbering.
bool solve_free(const Banded& h, const std::vector<int>& free, std::vector<double>& rhs) {
    const int m = int(free.size());
    // l[d][i] = L(i, i - d)
    std::array<std::vector<double>, kBand + 1> l;
    for (auto& v : l) v.assign(std::size_t(m), 0.0);
    for (int i = 0; i < m; ++i) {
        for (int d = kBand; d >= 0; --d) {
            const int j = i - d;  // L(i, j)
            if (j < 0) continue;
            double s = h.at(free[std::size_t(i)], free[std::size_t(j)]);
            for (int k = std::max(0, i - kBand); k < j; ++k)
                s -= l[std::size_t(i - k)][std::size_t(i)] * l[std::size_t(j - k)][std::size_t(j)];
            if (d == 0) {
                if (!(s > 0)) return false;
                l[0][std::size_t(i)] = std::sqrt(s);
            } else {
                l[std::size_t(d)][std::size_t(i)] = s / l[0][std::size_t(j)];
            }
        }
    }
    for (int i = 0; i < m; ++i) {  // L y = rhs
        double s = rhs[std::size_t(i)];
        for (int d = 1; d <= kBand && i - d >= 0; ++d)
            s -= l[std::size_t(d)][std::size_t(i)] * rhs[std::size_t(i - d)];
        rhs[std::size_t(i)] = s / l[0][std::size_t(i)];
    }
    for (int i = m - 1; i >= 0; --i) {  // L' x = y
        double s = rhs[std::size_t(i)];
        for (int d = 1; d <= kBand && i + d < m; ++d)
            s -= l[std::size_t(d)][std::size_t(i + d)] * rhs[std::size_t(i + d)];
        rhs[std::size_t(i)] = s / l[0][std::size_t(i)];
    }
    return true;
}

}  // namespace

PathSolution solve_path(const PathProblem& pb, const PathSolution* warm) {
    const int n = int(pb.ref.size());
    if (pb.lo.size() != pb.ref.size() || pb.hi.size() != pb.ref.size())
        throw std::invalid_argument("solve_path: ref, lo and hi differ in size");
    if (!(pb.weights.follow > 0))
        throw std::invalid_argument("solve_path: follow weight must be positive");
    PathSolution s;
    if (n == 0) return s;
    Banded h(n);
    std::vector<double> g(pb.ref.size(), 0.0);
    build(pb, h, g);

    // Start: the warm plan where it reaches, the reference beyond; its multipliers.
    const std::size_t size = pb.ref.size();
    std::vector<double> x(size), lambda(size, 0.0);
    for (int k = 0; k < n; ++k) {
        const bool have = warm && std::size_t(k) < warm->path.size();
        x[std::size_t(k)] = have ? warm->path[std::size_t(k)] : pb.ref[std::size_t(k)];
        if (warm && std::size_t(k) < warm->multiplier.size())
            lambda[std::size_t(k)] = warm->multiplier[std::size_t(k)];
    }
    double c = 0.0;  // the PDAS constant: the scale of H
    for (int k = 0; k < n; ++k) c = std::max(c, h.a[0][std::size_t(k)]);

    // state: -1 at lo, +1 at hi, 0 free
    std::vector<int> state(size, 2), next(size);
    std::vector<int> free;
    std::vector<double> rhs;
    // Full PDAS steps first; should they not settle (the Hessian is not an
    // M-matrix, so the method can cycle), one change of the active set per
    // step: the most violated bound enters, or the bound whose multiplier
    // has the wrong sign by the most leaves.
    const int pdas_iterations = 15, max_iterations = 15 + 4 * n;
    for (int it = 1; it <= max_iterations; ++it) {
        int worst = -1;
        double worst_violation = 0.0;
        for (int k = 0; k < n; ++k) {
            const std::size_t i = std::size_t(k);
            if (lambda[i] + c * (x[i] - pb.hi[i]) > 0)
                next[i] = 1;
            else if (lambda[i] + c * (x[i] - pb.lo[i]) < 0)
                next[i] = -1;
            else
                next[i] = 0;
            if (next[i] != state[i]) {
                const double v = state[i] == 0 ? std::max(x[i] - pb.hi[i], pb.lo[i] - x[i]) * c
                                               : std::fabs(lambda[i]);
                if (worst < 0 || v > worst_violation) worst = k, worst_violation = v;
            }
        }
        if (next == state) {
            s.converged = true;
            break;
        }
        if (it > pdas_iterations && worst >= 0) {
            const int flip = next[std::size_t(worst)];
            next = state;
            next[std::size_t(worst)] = flip;
        }
        state = next;
        s.iterations = it;
        free.clear();
        for (int k = 0; k < n; ++k) {
            const std::size_t i = std::size_t(k);
            if (state[i] == 1)
                x[i] = pb.hi[i];
            else if (state[i] == -1)
                x[i] = pb.lo[i];
            else
                free.push_back(k);
        }
        rhs.assign(free.size(), 0.0);
        for (std::size_t a = 0; a < free.size(); ++a) {
            const int k = free[a];
            double r = -g[std::size_t(k)];
            for (int j = std::max(0, k - kBand); j <= std::min(n - 1, k + kBand); ++j)
                if (state[std::size_t(j)] != 0) r -= h.at(k, j) * x[std::size_t(j)];
            rhs[a] = r;
        }
        if (!solve_free(h, free, rhs)) break;
        for (std::size_t a = 0; a < free.size(); ++a) x[std::size_t(free[a])] = rhs[a];
        // lambda = -(Hx + g) on the bounds, 0 on the free variables
        for (int k = 0; k < n; ++k) {
            const std::size_t i = std::size_t(k);
            if (state[i] == 0) {
                lambda[i] = 0.0;
                continue;
            }
            double hx = g[i];
            for (int j = std::max(0, k - kBand); j <= std::min(n - 1, k + kBand); ++j)
                hx += h.at(k, j) * x[std::size_t(j)];
            lambda[i] = -hx;
        }
    }
    for (int k = 0; k < n; ++k)
        x[std::size_t(k)] =
            std::clamp(x[std::size_t(k)], pb.lo[std::size_t(k)], pb.hi[std::size_t(k)]);
    s.path = std::move(x);
    s.multiplier = std::move(lambda);
    return s;
}

}  // namespace disstab
