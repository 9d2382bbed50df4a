#pragma once
// The planner's answer: per vehicle, one piecewise polynomial per axis (x, y, z, yaw) on
// the keyframe times, in real time (s) and space (m, rad).
#include "snapplan/geometry/clearance.h"
#include "snapplan/planner/model/problem.h"
#include "snapplan/planner/model/team.h"
#include "snapplan/planner/polynomial/piecewise_polynomial.h"
#include "snapplan/solvers/branch_and_bound.h"

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace snapplan::planner {

// Enum values travel in files: they only grow at the end.
enum class PlanStatus {
  kNotRun,        // the planner was not called
  kOptimal,       // every vehicle has its unique optimum
  kInvalid,       // the problem failed validation: see errors
  kSolverFailed,  // the KKT solve did not converge: see message
  kInfeasible,    // no trajectory meets the constraints: message names the conflicting one
  kUnsafe,        // the plan and its fallback exceed the safety thresholds (§6.3.3): keep the current plan
  kFeasible,      // every constraint holds, but a search limit stopped the proof of optimality: see the gap
  kTimeout,       // the time limit stopped the search: the best plan found and its gap
  kCollision,     // the plan's vehicle shape hits an obstacle between the time steps: see clearance
  kUnflyable,     // PlanOptions::require_feasible: a vehicle's feasibility verdict is not feasible
                  // (message: which limit, by how much, when); the plan is kept for diagnosis
};
std::string_view to_string(PlanStatus status);

// Worst violation max(0, g) of each kind of inequality, checked densely along the whole
// trajectory (not only at the samples the QP enforced), in the constraint's SI units;
// nullopt where the vehicle has no constraint of that kind.
struct ConstraintViolations {
  std::optional<double> corridor;
  std::optional<double> polytope;
  std::optional<double> derivative_bound;
  // MotionLimits: the largest excess over a limit as a fraction of it (motion_limit_excess).
  std::optional<double> motion_limit;
};

// How the continuous-time inequality rows of one vehicle ended (Guarantee::kContinuous,
// problem.h): the refinement rounds, the sub-intervals over all its continuous families, and
// the largest control-point excess Σ w r⁽ᵈ⁾ − bound at the returned plan — an upper bound on
// the excess anywhere on those constraints (≤ 0 up to the QP's tolerance: they hold at every
// instant, not only at samples).
struct ContinuousGuarantee {
  int rounds = 0;
  int intervals = 0;
  double certified_excess = 0.0;
};

// What segment-time optimisation (segment_times.h) did for one vehicle. The cost is the
// position cost plus yaw_weight × the yaw cost; the objective adds time_penalty × Σ T.
struct SegmentTimeResult {
  SegmentTimeMethod method = SegmentTimeMethod::kLbfgs;
  double time_penalty = 0.0;
  double yaw_weight = 0.0;
  std::vector<double> initial_durations, durations, minimum_durations;  // s, per segment
  double initial_cost = 0.0, cost = 0.0;                                // before and after
  double initial_objective = 0.0, objective = 0.0;
  std::vector<double> objective_history;  // at every accepted iterate, never increasing
  int iterations = 0;
  int solves = 0;          // QP solves (one per durations tried)
  bool converged = false;  // the tolerance was met, not an iteration limit
};

// Feasibility of a plan for its vehicle (feasibility.h says how peaks and bounds are found).
// Enum values travel in files: they only grow at the end.
enum class Verdict { kFeasible, kInfeasible, kUndetermined };
std::string_view to_string(Verdict verdict);  // "feasible", "infeasible", "undetermined"
std::optional<Verdict> verdict_from_string(std::string_view name);

// The extreme value of one quantity over the plan.
struct Peak {
  std::string quantity;  // "speed", "thrust_min", "rotor_2_speed_max", … (file names)
  std::string unit;      // SI, and rpm for rotor speeds
  bool minimum = false;  // the lowest value (the limit, if any, is a lower bound)
  double value = 0.0;    // attained at `time`
  double time = 0.0;
  int segment = 0;
  double bound = 0.0;  // the true extremum is within [value, bound] (max) or [bound, value] (min)
  bool certified = false;
  std::optional<double> limit;
  std::optional<Verdict> verdict;  // with a limit

  // How far the attained value is past the limit (positive: infeasible); 0 without one.
  double excess() const;
};

struct FeasibilityReport {
  Verdict verdict = Verdict::kFeasible;
  std::vector<Peak> peaks;
  int samples = 0;               // flatness-map evaluations (grid and refinement)
  int free_fall_samples = 0;     // thrust ≈ 0: attitude undetermined there
  int yaw_singular_samples = 0;  // z_B ∥ x_C
  // The smallest time scale α that makes every verdict feasible (time_scaled(plan, α)),
  // when it was asked for; see minimum_time_scale().
  std::optional<double> minimum_time_scale;
  double applied_time_scale = 1.0;  // the plan was slowed by this factor to fit (--fit-limits)

  const Peak* find(std::string_view quantity) const;
  // The limit-bearing peak that is closest to (or furthest past) its limit, relative to it.
  const Peak* worst() const;
};

// The §6.3.3 safety check of one trajectory: per-axis peaks max|dᵈx_a/dtᵈ| (certified, as
// in feasibility.h) for d = 1..4 against the vehicle's thresholds.
struct SafetyCheck {
  std::array<std::array<double, 3>, 4> peaks{};  // [d − 1][axis], SI units
  std::array<std::array<double, 3>, 4> times{};  // where each peak occurs, s
  std::vector<std::string> exceeded;             // "jerk z 41.2 > 40 at t = 0.31 s"
  bool safe() const { return exceeded.empty(); }
};
struct SafetyReport {
  SafetyCheck planned;                  // the trajectory as the keyframes ask
  std::optional<SafetyCheck> fallback;  // re-planned with the final velocity free, when tried
  bool fallback_used = false;           // the returned trajectory is the fallback
};

// What the collision search (collision_avoidance.h, thesis §7.2.3–7.2.4, §7.3.3) did for one
// vehicle or a team. Cost and bound are the objective Σ_q μ_q J_q in the plan's units (one
// vehicle of weight 1: its position cost).
struct ObstacleSearch {
  solvers::SearchStatus status = solvers::SearchStatus::kNotRun;  // the branch and bound's
  int n_c = 0;                                                    // (7.9) continuous variables, 3 n_w n_p
  double n_b = 0.0;        // (7.10) as printed in the thesis, n_w n_k Π_o n_f(o) (n_q = 1)
  long face_binaries = 0;  // the big-M form's binaries (7.5): n_w n_k Σ_o n_f(o) — we branch on disjunctions
  int disjunctions = 0;    // (obstacle, time) pairs: n_k per segment and the keyframes
  int disjunctions_used = 0;  // given to the branch and bound: those some solution violated (lazy)
  int rounds = 0;             // times pairs were added: at the start, then by node solutions (lazy)
  int refined = 0;  // (obstacle, time) disjunctions added at refinement times (collision.refine_points)
  Guarantee guarantee = Guarantee::kContinuous;  // collision.guarantee of the search
  int steps_per_segment = 0;  // n_k it used: collision.steps_per_segment, or refined (search_collisions)
  // Continuous: intervals split where the control points' hull held the optimum back, over
  // that many rounds of the search (search_collisions).
  int split_intervals = 0, split_rounds = 0;
  long nodes = 0;
  long qp_iterations = 0;
  int incumbents = 0;
  double time_to_first_s = 0.0;    // T1: the first obstacle-avoiding plan
  double time_to_optimal_s = 0.0;  // T_opt: when the returned plan was found
  double time_s = 0.0;
  double cost = 0.0, bound = 0.0, gap = 0.0;
};

// The FCL check of the real vehicle shape along the whole trajectory (clearance_check.h):
// positions every `spacing` s; between samples the vehicle moves relative to any obstacle by
// at most (peak speed + obstacle speed) · spacing / 2, so no point of the trajectory is
// closer than `lower_bound`.
struct ClearanceReport {
  geometry::VehicleShape shape = geometry::VehicleShape::kBox;
  double clearance = 0.0;    // smallest sampled distance to any obstacle, m (0 in collision)
  double lower_bound = 0.0;  // clearance − the motion between samples: certified
  // The clearance the plan's Bernstein control points certify (clearance_check.h): on every
  // piece between collision steps, the margin plus how far beyond the farthest inflated face
  // of each obstacle all the position's control points lie. A bound of the world-aligned
  // collision box's distance (and of the cylinder within it) where positive; ≤ 0: the
  // control points do not show the path clear. With collision.guarantee continuous the search
  // keeps it ≥ margin.
  double certified = 0.0;
  double time = 0.0;  // where the smallest clearance is
  std::string obstacle;
  // A sample collides, or none does but neither lower_bound nor certified is positive (the
  // shapes may touch between samples: clearance > 0 then, and the collision is placed at the
  // smallest clearance).
  bool collision = false;
  double collision_time = 0.0;  // the first sampled collision, or the closest sample
  std::string collision_obstacle;
  int samples = 0;
  double spacing = 0.0;  // s
};

// The separation of one pair of vehicles along the whole plan (separation_check.h), over
// the time both fly, sampled every `spacing` s: between samples the pair's relative
// position moves by at most (peak speed of a + of b) · spacing / 2, so the bounds hold at
// every instant.
struct PairSeparation {
  std::string a, b;  // vehicle ids
  Separation rule;   // the distances enforced (team.h)
  // The real shapes (collision.shape for a, the collision box for b) by FCL, m.
  double distance = 0.0, distance_time = 0.0, distance_bound = 0.0;
  // separation_slack of the centres: ≥ 0 where the rule holds, m.
  double slack = 0.0, slack_time = 0.0, slack_bound = 0.0;
  // The slack the Bernstein control points of r_a − r_b certify for the whole time both fly:
  // on every interval between consecutive collision steps of either vehicle, the best side
  // of the rule held by all of them (the difference lies in their hull). ≥ 0 (to rounding)
  // with collision.guarantee continuous.
  double certified_slack = 0.0;
  // The shapes may touch (distance_bound ≤ 0) or the rule is broken by more than
  // collision.margin at a sample: the plan is a collision.
  bool collision = false;
  int samples = 0;
  double spacing = 0.0;  // s
};

// How a team was planned (thesis §7.3) and how far apart its vehicles stay.
struct TeamReport {
  // Planned as one mixed-integer problem: some pair broke its rule when each vehicle was
  // planned on its own. Otherwise those plans keep every rule and are the team's optimum.
  bool joint = false;
  std::optional<ObstacleSearch> search;            // the team's branch and bound, when joint (n_b: (7.10))
  double n_b_obstacles = 0.0, n_b_vehicles = 0.0;  // the two terms of (7.10)
  int pair_steps = 0;                              // (pair, step) disjunctions at the collision time steps
  int refined_steps = 0;                           // (pair, time) disjunctions added between the steps
  double weighted_cost = 0.0;                      // Σ_q μ_q J_q, the objective (7.7)
  std::vector<PairSeparation> pairs;
};

// How an intercept request was resolved (intercept.h): the chosen time, the target's predicted
// state there, the position cost J there and the evaluations of J the choice took.
struct InterceptReport {
  double time = 0.0, cost = 0.0;
  std::array<double, 3> position{}, velocity{};
  int evaluations = 0;
};

struct VehiclePlan {
  std::string id;
  std::string model;
  std::vector<PiecewisePolynomial> axes;  // x, y, z, yaw (index = Axis)
  double cost = 0.0;                      // Σ over x, y, z of ∫(d^{k_r}/dt^{k_r})², SI units
  double yaw_cost = 0.0;                  // ∫(d^{k_ψ}ψ/dt^{k_ψ})²
  ConstraintViolations constraint_violation;
  std::optional<ContinuousGuarantee> continuous;   // with continuous inequality constraints
  std::optional<SegmentTimeResult> segment_times;  // when the problem asked for it
  std::optional<InterceptReport> intercept;        // when the problem asked for it
  VehicleParameters parameters;                    // the problem's inline vehicle parameters
  std::optional<FeasibilityReport> feasibility;    // PlanOptions::feasibility
  std::optional<SafetyReport> safety;              // when the vehicle has safety thresholds
  std::optional<ObstacleSearch> obstacle_search;   // when the problem has obstacles
  std::optional<ClearanceReport> clearance;        // when the problem has obstacles

  const PiecewisePolynomial& axis(Axis a) const { return axes[static_cast<int>(a)]; }
  // Evaluation at time t (s; clamped to the plan's span as PiecewisePolynomial::evaluate is):
  // the order-th derivative of the position (0 position, 1 velocity, … 4 snap), of yaw.
  Eigen::Vector3d derivative(double t, int order) const;
  Eigen::Vector3d position(double t) const { return derivative(t, 0); }
  Eigen::Vector3d velocity(double t) const { return derivative(t, 1); }
  Eigen::Vector3d acceleration(double t) const { return derivative(t, 2); }
  double yaw(double t, int order = 0) const { return axis(Axis::kYaw).evaluate(t, order); }
  // One row per time: the order-th derivative of x, y, z (N × 3), or of yaw (N).
  Eigen::MatrixX3d sample(const Eigen::VectorXd& times, int order = 0) const;
  Eigen::VectorXd sample_yaw(const Eigen::VectorXd& times, int order = 0) const;
  double start_time() const { return axes.front().start_time(); }
  double end_time() const { return axes.front().end_time(); }
};

// Which solver took a plan's inequalities (kNone: there were none, the KKT solve alone).
// Values travel in files: they only grow at the end.
enum class QpSolverKind { kNone, kActiveSet, kIpopt, kBranchAndBound };
std::string_view to_string(QpSolverKind kind);  // "none", "active_set", "ipopt", "branch_and_bound"

struct SolveStatistics {
  int variables = 0;  // over all vehicles and axes
  int constraints = 0;
  int factorizations = 0;    // KKT factorisations (axes sharing a pattern share one)
  int refinement_steps = 0;  // the most any right-hand side needed
  // The worst residual of the solves, nondimensional: ‖·‖∞ of the KKT conditions for the
  // sparse and QP solves, the relative backward error for the chain solver.
  double kkt_residual = 0.0;
  int inequalities = 0;        // sampled inequality rows given to the QP solver
  int active_constraints = 0;  // of them, active at the optimum
  int qp_iterations = 0;       // active-set changes (or interior-point iterations)
  int reused_solutions = 0;    // axes mapped from a cached nondimensional solution (§6.2.2)
  QpSolverKind qp_solver = QpSolverKind::kNone;  // which solver took the inequalities

  // Adds the counts of another solve (the worst residual and refinement count; its solver
  // name when it has one).
  void add(const SolveStatistics& part);
};

// Where a plan's wall-clock time went, s. `solve_s` is the rest of solve_time_s: the KKT and
// QP solves, segment-time optimisation (its own problems included), the collision searches
// (their node rows included), the §6.3.3 safety checks. Kept in memory for the benchmark
// runner (docs/benchmarks.md); files keep only solve_time_s.
struct PhaseTimes {
  double validation_s = 0.0;
  double build_s = 0.0;  // constructing each MinSnapProblem and JointPositionQp
  double solve_s = 0.0;
  double feasibility_s = 0.0;  // the feasibility reports, and fitting to the limits
  double clearance_s = 0.0;    // the dense checks: inequalities, FCL clearance and pair separations
};

struct Plan {
  PlanStatus status = PlanStatus::kNotRun;
  std::string message = "the planner was not run";
  std::vector<ValidationError> errors;  // when kInvalid
  // What the planner changed or suspects in the problem, with the paths: yaws moved to the
  // nearest turn, yaws that look like degrees (yaw.h).
  std::vector<ValidationError> warnings;
  Basis basis;
  std::vector<VehiclePlan> vehicles;
  double cost = 0.0;  // Σ over vehicles
  double yaw_cost = 0.0;
  double solve_time_s = 0.0;  // validation, construction, solve and mapping back
  PhaseTimes phases;
  SolveStatistics statistics;
  std::optional<TeamReport> team;  // with two or more vehicles planned as a team

  // A trajectory for every vehicle that meets every constraint (optimal, or with a gap). A
  // timeout before any plan was found (no vehicles) is not ok.
  bool ok() const {
    return (status == PlanStatus::kOptimal || status == PlanStatus::kFeasible ||
            status == PlanStatus::kTimeout) &&
           !vehicles.empty();
  }
  std::string brief() const;   // one line
  std::string report() const;  // a few lines per vehicle, for `snapplan plan`
};

// Time scaling of a plan (polynomial_scaling.h is the exact map of each axis).
// One vehicle's plan time-scaled by α about `origin` (by default its start time): t → origin
// + α (t − origin); costs recomputed. Its feasibility and safety reports are dropped (they do
// not scale), so are the clearance check (obstacles may move) and the derivative-bound check
// (bounds scale by α⁻ᵈ); corridor and polytope checks carry over.
VehiclePlan time_scaled(const VehiclePlan& plan, double alpha, std::optional<double> origin = std::nullopt);

}  // namespace snapplan::planner
