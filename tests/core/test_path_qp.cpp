// The bounded path QP (src/plan/path_qp.hpp) against a dense solve and
// its optimality conditions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/core.hpp>

#include "plan/path_qp.hpp"

using namespace disstab;

namespace {

// The objective, evaluated directly from its definition.
double objective(const PathProblem& pb, const std::vector<double>& p) {
    std::vector<double> all(pb.history.end() - std::min<std::ptrdiff_t>(3, pb.history.size()),
                            pb.history.end());
    const int past = int(all.size());
    all.insert(all.end(), p.begin(), p.end());
    double f = 0;
    for (std::size_t k = 0; k < p.size(); ++k)
        f += pb.weights.follow * std::pow(p[k] - pb.ref[k], 2);
    const double w[4] = {0, pb.weights.velocity, pb.weights.acceleration, pb.weights.jerk};
    for (int i = 1; i < int(all.size()); ++i) {
        if (i >= past) {}  // every difference touching a variable counts
        const double d1 = all[i] - all[i - 1];
        if (i >= past) f += w[1] * d1 * d1;
        const std::size_t k = std::size_t(i - past);  // the variable the row ends at
        const double scale = i >= past && k < pb.weights.acceleration_scale.size()
                                 ? pb.weights.acceleration_scale[k]
                                 : 1.0;
        if (i >= 2 && i >= past)
            f += w[2] * scale * std::pow(all[i] - 2 * all[i - 1] + all[i - 2], 2);
        if (i >= 3 && i >= past)
            f += w[3] * std::pow(all[i] - 3 * all[i - 1] + 3 * all[i - 2] - all[i - 3], 2);
    }
    return f;
}

PathProblem random_problem(int n, std::mt19937& rng, double half_width) {
    std::normal_distribution<double> noise(0.0, 5.0);
    PathProblem pb;
    pb.weights = {1.0, 2.0, 50.0, 100.0, {}, {}};
    double walk = 0;
    for (int k = 0; k < n; ++k) {
        walk += noise(rng) * 0.3;
        const double r = walk + noise(rng);
        pb.ref.push_back(r);
        pb.lo.push_back(r - half_width);
        pb.hi.push_back(r + half_width);
    }
    pb.history = {1.0, 0.5, 0.2};
    return pb;
}

}  // namespace

TEST(PathQp, UnboundedMatchesTheNormalEquations) {
    std::mt19937 rng(3);
    PathProblem pb = random_problem(40, rng, HUGE_VAL);
    const PathSolution s = solve_path(pb);
    ASSERT_TRUE(s.converged);
    // Dense normal equations by finite differences of the objective (it is quadratic).
    const int n = 40;
    cv::Mat h(n, n, CV_64F), g(n, 1, CV_64F);
    std::vector<double> zero(n, 0.0);
    const double f0 = objective(pb, zero);
    for (int i = 0; i < n; ++i) {
        std::vector<double> ei(n, 0.0);
        ei[i] = 1;
        const double fi = objective(pb, ei);
        for (int j = 0; j < n; ++j) {
            std::vector<double> eij = ei;
            eij[j] += 1;
            std::vector<double> ej(n, 0.0);
            ej[j] = 1;
            h.at<double>(i, j) = objective(pb, eij) - fi - objective(pb, ej) +
                                 f0;  // = H_ij (+H_ii on i==j handled below)
        }
    }
    for (int i = 0; i < n; ++i) {
        std::vector<double> ei(n, 0.0), mi(n, 0.0);
        ei[i] = 1, mi[i] = -1;
        g.at<double>(i) = 0.5 * (objective(pb, ei) - objective(pb, mi));
        h.at<double>(i, i) = objective(pb, ei) + objective(pb, mi) - 2 * f0;
    }
    cv::Mat x;
    ASSERT_TRUE(cv::solve(h, -g, x, cv::DECOMP_CHOLESKY));
    for (int i = 0; i < n; ++i) EXPECT_NEAR(s.path[i], x.at<double>(i), 1e-6) << i;
}

TEST(PathQp, BoundedSolutionIsFeasibleAndOptimal) {
    std::mt19937 rng(11);
    for (int trial = 0; trial < 20; ++trial) {
        PathProblem pb = random_problem(60, rng, 2.0);
        const PathSolution s = solve_path(pb);
        EXPECT_TRUE(s.converged) << trial;
        for (int k = 0; k < 60; ++k) {
            EXPECT_GE(s.path[k], pb.lo[k] - 1e-12);
            EXPECT_LE(s.path[k], pb.hi[k] + 1e-12);
        }
        // No feasible move along a coordinate lowers the objective (convex: a
        // coordinate-wise optimum of a box QP with a strictly convex objective is
        // necessary; checked with small steps).
        const double f = objective(pb, s.path);
        for (int k = 0; k < 60; ++k)
            for (double step : {-1e-4, 1e-4}) {
                std::vector<double> q = s.path;
                q[k] = std::clamp(q[k] + step, pb.lo[k], pb.hi[k]);
                EXPECT_GE(objective(pb, q), f - 1e-9) << "trial " << trial << " k " << k;
            }
    }
}

// The per-row acceleration factors (the window plan's Huber reweighting)
// enter the objective row by row: the bounded answer is still optimal for
// the objective with the factors, and differs from the one without.
TEST(PathQp, PerRowAccelerationScaleIsOptimal) {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> factor(0.01, 1.0);
    for (int trial = 0; trial < 10; ++trial) {
        PathProblem pb = random_problem(50, rng, 2.0);
        const PathSolution plain = solve_path(pb);
        for (int k = 0; k < 50; ++k) pb.weights.acceleration_scale.push_back(factor(rng));
        const PathSolution s = solve_path(pb);
        EXPECT_TRUE(s.converged) << trial;
        const double f = objective(pb, s.path);
        double moved = 0;
        for (int k = 0; k < 50; ++k) {
            EXPECT_GE(s.path[k], pb.lo[k] - 1e-12);
            EXPECT_LE(s.path[k], pb.hi[k] + 1e-12);
            moved = std::max(moved, std::fabs(s.path[k] - plain.path[k]));
            for (double step : {-1e-4, 1e-4}) {
                std::vector<double> q = s.path;
                q[k] = std::clamp(q[k] + step, pb.lo[k], pb.hi[k]);
                EXPECT_GE(objective(pb, q), f - 1e-9) << "trial " << trial << " k " << k;
            }
        }
        EXPECT_GT(moved, 1e-3) << trial;
    }
}

TEST(PathQp, WarmStartGivesTheSameAnswer) {
    std::mt19937 rng(5);
    PathProblem pb = random_problem(50, rng, 1.5);
    const PathSolution cold = solve_path(pb);
    const PathSolution warm = solve_path(pb, &cold);
    EXPECT_LE(warm.iterations, 1);
    for (int k = 0; k < 50; ++k) EXPECT_NEAR(warm.path[k], cold.path[k], 1e-9);
}

// Long, heavily bounded problems may not converge (the active set cycles):
// the answer is still inside the bounds.
TEST(PathQp, UnconvergedAnswersStayInsideTheBounds) {
    std::mt19937 rng(8);
    PathProblem pb = random_problem(600, rng, 3.0);
    const PathSolution s = solve_path(pb);
    ASSERT_EQ(s.path.size(), 600u);
    for (int k = 0; k < 600; ++k) {
        EXPECT_GE(s.path[k], pb.lo[k]);
        EXPECT_LE(s.path[k], pb.hi[k]);
    }
}
