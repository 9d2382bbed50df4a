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

#include <string>
#include <vector>

namespace snapplan::planner {

struct DurationGradient {
  double cost = 0.0;        // Σ over x, y, z of ∫‖dᵏr/dtᵏ‖² dt at the vehicle's keyframe times (SI)
  Eigen::VectorXd gradient; // ∂cost/∂T_w, w = 0..m−1, with Σ T held fixed (see above)
  int solves = 0;           // KKT factorisations used (axes sharing a pattern share one)
};

// For a vehicle of a valid problem without inequalities. Throws std::invalid_argument
// otherwise (the inequality case needs the active multipliers of the QP issue's solver).
DurationGradient position_cost_gradient(const Vehicle& vehicle, const Basis& basis);

// Constrained gradient descent on the simplex Σ T_w = t_m (6.6), with backtracking (Armijo)
// line search. Directions: the thesis's g_i (1 in place i, −1/(m−1) elsewhere, so that
// Σ g_i = 0 for m segments; the thesis's −1/(m−2) would not sum to zero unless m counted
// keyframes), whose directional derivatives are either forward finite differences (the
// thesis) or exact (the gradient above). Both give the descent direction −P∇f, P the
// projection onto Σ dT = 0.
enum class SegmentTimeGradient { kFiniteDifference, kExact };

struct SegmentTimeOptions {
  SegmentTimeGradient gradient = SegmentTimeGradient::kExact;
  double minimum_duration_fraction = 0.02;  // T_w ≥ this × t_m / m, so no segment collapses
  int max_iterations = 200;
  double relative_tolerance = 1e-10;        // stop when the cost decreases by less, relatively
  double finite_difference_step = 1e-6;     // × t_m / m, for kFiniteDifference
  bool valid(std::string* why) const;
};

struct SegmentTimeResult {
  std::vector<double> initial_durations, durations;  // s
  std::vector<double> cost_history;                  // the cost at every accepted iterate
  int iterations = 0;
  int solves = 0;                                    // KKT factorisations in all
  bool converged = false;                            // the tolerance, not the iteration limit
};

// Optimises the segment durations of a vehicle keeping its total time (and its first
// keyframe's time). Throws std::invalid_argument like position_cost_gradient, or on bad options.
SegmentTimeResult optimize_segment_times(const Vehicle& vehicle, const Basis& basis,
                                         const SegmentTimeOptions& options = {});

// The quasi-Newton variant: L-BFGS (memory 8, Armijo backtracking) on the reparametrisation
// T = T_min + (t_m − m T_min) softmax(z), which keeps Σ T = t_m and T ≥ T_min by
// construction; ∂f/∂z_j = u_j (g_j − Σ_i u_i g_i) (t_m − m T_min), u = softmax(z), g the
// exact gradient. Same options (the gradient field is ignored) and result.
SegmentTimeResult optimize_segment_times_lbfgs(const Vehicle& vehicle, const Basis& basis,
                                               const SegmentTimeOptions& options = {});

// The vehicle with keyframe times t_0 + Σ_{v<w} T_v.
Vehicle with_durations(const Vehicle& vehicle, const std::vector<double>& durations);

}  // namespace snapplan::planner
