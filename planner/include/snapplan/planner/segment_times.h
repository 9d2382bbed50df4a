#pragma once
// Segment times (thesis §6.2.1 "Optimal segment times", (6.6)): the optimal position cost
// f(T) of a vehicle as a function of its segment durations T, and its exact gradient.
//
// Gradient. At the primal-dual optimum (x, λ) of the nondimensional QP of each axis, the
// envelope theorem gives ∂f̃/∂T̃_w = ∂/∂T̃_w [½ xᵀH x + λᵀ(A x − b)] (MinSnapProblem::
// duration_gradient), at the price of the solve alone. The real cost is Σ_a β₂,a² α^{1−2k}
// f̃_a(T/α); holding α (half the mean duration) fixed, ∂f/∂T_w = Σ_a β₂,a² α^{−2k} ∂f̃_a/∂T̃_w.
// That partial derivative is the exact derivative along every direction that keeps Σ T_w
// (hence α) fixed — the simplex Σ T = t_m of (6.6) — which is the only one (6.6) needs.
#include "snapplan/planner/problem.h"

#include <Eigen/Dense>

namespace snapplan::planner {

struct DurationGradient {
  double cost = 0.0;        // Σ over x, y, z of ∫‖dᵏr/dtᵏ‖² dt at the vehicle's keyframe times (SI)
  Eigen::VectorXd gradient; // ∂cost/∂T_w, w = 0..m−1, with Σ T held fixed (see above)
  int solves = 0;           // KKT factorisations used (axes sharing a pattern share one)
};

// For a vehicle of a valid problem without inequalities. Throws std::invalid_argument
// otherwise (the inequality case needs the active multipliers of the QP issue's solver).
DurationGradient position_cost_gradient(const Vehicle& vehicle, const Basis& basis);

}  // namespace snapplan::planner
