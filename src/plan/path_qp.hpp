// The optimisation every constrained planner solves, one path component
// (x, y or angle) at a time: the steadiest path through a tube.
//
//   minimise   follow * sum_k (p_k - ref_k)^2
//            + velocity * sum (D1 p)^2 + acceleration * sum (D2 p)^2 + jerk * sum (D3 p)^2
//   subject to lo_k <= p_k <= hi_k,          k = 0 .. n-1,
//
// where Dj are the j-th finite differences, reaching back into the already
// committed frames (`history`, fixed) so that a plan continues the path it
// follows. Without the bounds this is the Whittaker-Henderson smoother
// (a low-pass whose cut-off the weight ratios set); the bounds are the crop
// budget. It is the L2 form of the objective of Grundmann, Kwatra and Essa,
// "Auto-Directed Video Stabilization with Robust L1 Optimal Camera Paths"
// (CVPR 2011): L2 because the smooth (low-jerk) paths it gives leave the
// least high-frequency motion, which is what a viewer sees as shake, and
// because a bounded QP with a banded Hessian solves in O(n) per iteration
// with no LP library.
//
// Solver: the primal-dual active set method for bound-constrained QPs
// (Hintermueller, Ito and Kunisch, SIAM J. Optim. 13(3), 2003), each step a
// banded Cholesky solve on the free variables (the Hessian has bandwidth 3,
// and so has any principal submatrix of it). It converges in a few steps
// from a warm start (the previous frame's plan); the result is clamped into
// the bounds in any case, so the budget holds even if it has not.
#pragma once

#include <vector>

namespace disstab {

struct PathWeights {
    double follow = 1.0;  ///< > 0: pull towards ref (keeps the problem strictly convex)
    double velocity = 0.0;
    double acceleration = 0.0;
    double jerk = 0.0;
    /// Optional, per row k of the acceleration term (the second difference
    /// ending at p_k): a factor on `acceleration` there. Empty: 1 everywhere.
    /// The window plan sets it to make the term a Huber penalty by
    /// iteratively reweighted least squares (window_plan.cpp).
    std::vector<double> acceleration_scale;
    /// Optional, per frame k: a factor on `follow` there. Empty: 1 everywhere.
    std::vector<double> follow_scale;
};

struct PathProblem {
    std::vector<double> ref, lo, hi;  ///< size n each; lo <= hi
    std::vector<double> history;  ///< committed values before p_0, oldest first (at most 3 used)
    PathWeights weights;
};

struct PathSolution {
    std::vector<double> path;        ///< p_0 .. p_{n-1}, inside the bounds
    std::vector<double> multiplier;  ///< bound multipliers, for the next warm start
    int iterations = 0;
    bool converged = false;
};

/// `warm` (optional, any size): a previous solution aligned with p_0; used
/// as far as it reaches to choose the starting active set.
PathSolution solve_path(const PathProblem& problem, const PathSolution* warm = nullptr);

}  // namespace disstab
