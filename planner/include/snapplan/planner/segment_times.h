#pragma once
// Segment times (thesis §6.2.1 "Optimal segment times", (6.6)): the optimal position cost
// f(T) of a vehicle as a function of its segment durations T, its exact gradient, and four
// ways to minimise f(T) + k_T Σ T_w over the feasible durations.
//
// Gradient. At the primal-dual optimum (x, λ, μ) of the nondimensional QP, the envelope
// theorem gives ∂f̃/∂T̃_w = ∂/∂T̃_w [½ xᵀH x + λᵀ(A x − b) + μᵀ(G x − h)] at the price of the
// solve alone (MinSnapProblem::duration_gradient; JointPositionQp adds the active sample
// rows of corridors, polytopes and bounds). The real cost is f = Σ_a β₂,a² α^{1−2k}
// f̃_a(T/α; b̃_a(α)) for *every* α > 0 — the change of variables is exact whatever α is — so
// holding α constant, ∂f/∂T_w = Σ_a β₂,a² α^{−2k} ∂f̃_a/∂T̃_w is the full partial derivative,
// along any direction (not only those keeping Σ T fixed). With inequalities f is
// continuous and piecewise smooth; where the active set changes the formula gives a
// one-sided derivative.
//
// Feasible durations. Keyframes whose time is pinned (Keyframe::time_fixed, always the
// first, and the last unless the total is free) split the segments into groups; a group
// between two pinned keyframes keeps its sum, a group after the last pinned one (free total,
// k_T > 0) does not. Every T_w ≥ T_min,w = minimum_duration_fraction × (its group's initial
// mean duration), so no segment collapses.
//
// Methods (SegmentTimeMethod):
//  - kFiniteDifference — the thesis: directional derivatives along g_i by forward
//    differences, g_i = 1 in place i and −1/(m_g−1) elsewhere in its group of m_g segments,
//    so Σ g_i = 0 (the thesis's −1/(m−2) sums to zero only if m counts keyframes); e_i on
//    free segments. Then the descent below.
//  - kGradient — the same descent with the exact gradient. Both take d = −P ĝ (P: minus the
//    group mean on each fixed-sum group, holding segments at their minimum out), a
//    backtracking (Armijo) line search capped at the largest step that keeps T ≥ T_min.
//  - kLbfgs — L-BFGS (memory 8, Armijo) on T = T_min + F_g softmax(z_g) per fixed-sum group
//    (F_g its time above the minima) and T = T_min + exp(z) on free segments, which keeps
//    the bounds and sums by construction; ∂f/∂z by the chain rule from the exact gradient.
//  - kNlopt — NLopt's SLSQP (solvers/slsqp.h) on T scaled to order one, with the group sums as equality
//  constraints and
//    T ≥ T_min as bounds, exact gradient; the best point it evaluated is the result.
#include "snapplan/planner/formulation/direct_min_snap.h"
#include "snapplan/planner/formulation/joint_position_qp.h"
#include "snapplan/planner/formulation/nondimensional.h"
#include "snapplan/planner/formulation/qp_backend.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"

#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

namespace snapplan::planner {

struct DurationGradient {
  PlanStatus status = PlanStatus::kNotRun;  // kOptimal, or why the QP at these durations failed
  std::string message;
  // Σ over x, y, z of ∫‖dᵏr/dtᵏ‖² dt (SI), plus yaw_weight × ∫(d^{k_ψ}ψ/dt^{k_ψ})² dt: the yaw
  // QP is equality-only, so its part of the gradient is MinSnapProblem::duration_gradient too.
  double cost = 0.0;
  Eigen::VectorXd gradient;  // ∂cost/∂T_w, w = 0..m−1 (see above)
  bool ok() const { return status == PlanStatus::kOptimal; }
};

// f(T) of one vehicle of a valid problem: solves its position QP at given durations
// (directly, or with its inequalities as one QP warm-started from the last active set and
// its continuous families refined as the planner refines them, solve_refined) and returns
// cost and gradient. Keeps the solvers' analyses between calls.
class SegmentCostFunction {
 public:
  SegmentCostFunction(const Vehicle& vehicle, size_t index, const Basis& basis,
                      QpBackend backend = QpBackend::kAuto, RefinementOptions refinement = {},
                      double yaw_weight = 0.0);
  DurationGradient evaluate(const std::vector<double>& durations);
  int solves() const { return solves_; }

 private:
  const Vehicle& vehicle_;
  size_t index_;
  Basis basis_;
  QpBackend backend_;
  RefinementOptions refinement_;
  double yaw_weight_;
  // The direct solve of the axes in `axes` (one pattern) added to result, weighted.
  bool add_direct(const std::vector<int>& axes, const std::shared_ptr<const LegendreBasis>& basis,
                  const NondimensionalFrame& frame, const std::vector<Keyframe>& keyframes,
                  DirectMinSnapSolver& solver, double weight, DurationGradient& result);

  DirectMinSnapSolver solver_, yaw_solver_;
  std::vector<int> active_set_;  // of the last QP solved
  bool refined_before_ = false;  // that QP was refined or took in lazy rows: its rows are not the first QP's
  int solves_ = 0;
};

struct SegmentTimeOptions {
  SegmentTimeMethod method = SegmentTimeMethod::kLbfgs;
  double time_penalty = 0.0;                // k_T; > 0 frees the total (see above)
  double minimum_duration_fraction = 0.02;  // T_min,w as a fraction of its group's mean duration
  int max_iterations = 200;                 // descent/L-BFGS iterations, or NLopt evaluations / 5
  double relative_tolerance = 1e-10;        // stop when the objective decreases by less, relatively
  double finite_difference_step = 1e-6;     // × the group's mean duration, for kFiniteDifference
  QpBackend backend = QpBackend::kAuto;
  RefinementOptions refinement = {};  // of continuous inequality families (joint_position_qp.h)
  double yaw_weight = 1.0;            // of the yaw cost in the objective (TimeOptimization::yaw_weight)
  bool valid(std::string* why) const;
};

// The options a problem's `time` asks for.
SegmentTimeOptions segment_time_options(const TimeOptimization& time);

// Optimises the segment durations of vehicle `index` of a valid problem, starting from its
// keyframe times. Throws std::invalid_argument on bad options; a QP that fails at the
// starting durations gives a result with `status` set (and the starting durations).
struct SegmentTimeOutcome {
  PlanStatus status = PlanStatus::kNotRun;
  std::string message;
  SegmentTimeResult result;
  bool ok() const { return status == PlanStatus::kOptimal; }
};
SegmentTimeOutcome optimize_segment_times(const Vehicle& vehicle, size_t index, const Basis& basis,
                                          const SegmentTimeOptions& options = {});

// "As fast as the vehicle allows" (TimeOptimization::fastest, allocated times): the smallest
// factor s for which the vehicle's QP at durations s·T (T its keyframe times' durations) is
// feasible — its MotionLimits and other inequalities, refined as the plan is — found by
// doubling or halving s from 1 until a feasible and an infeasible factor bracket it, then by
// bisection until they are within kFastestTolerance of each other (relatively); the feasible
// end is the result. The ratios between the segments stay; feasibility is monotone in s
// when every fixed derivative of order ≥ 1 is zero (slower keeps every limit: their sets hold
// rest and hover), otherwise the result is feasible but not proven the smallest. Halving stops
// where a segment would fall below kMinSegmentDuration (the limits do not bind); doubling
// fails (kInfeasible) past kMaxMagnitude seconds.
// The search refines the continuous families at most kFastestRefinementRounds times per
// solve (and so does segment-time optimisation at the limits): a coarser hull is a
// restriction, so the times it finds stay feasible when the plan is then refined fully, and a
// few rounds cost far less than the default eight.
inline constexpr double kFastestTolerance = 1e-3;
inline constexpr int kFastestRefinementRounds = 5;
struct FastestOutcome {
  PlanStatus status = PlanStatus::kNotRun;  // kOptimal: `durations` keep the limits
  std::string message;
  std::vector<double> durations;
  double scale = 1.0;  // s
  int solves = 0;
  bool ok() const { return status == PlanStatus::kOptimal; }
};
FastestOutcome fastest_durations(const Vehicle& vehicle, size_t index, const Basis& basis,
                                 QpBackend backend = QpBackend::kAuto, RefinementOptions refinement = {});

// The vehicle with keyframe times t_0 + Σ_{v<w} T_v, except that pinned keyframes (and the
// last one when `keep_end` holds) keep their times exactly.
Vehicle with_durations(const Vehicle& vehicle, const std::vector<double>& durations, bool keep_end = true);

}  // namespace snapplan::planner
