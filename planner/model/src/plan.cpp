#include "snapplan/planner/model/plan.h"

#include "snapplan/planner/polynomial/polynomial_scaling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace snapplan::planner {

std::string_view to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kNotRun:
      return "not_run";
    case PlanStatus::kOptimal:
      return "optimal";
    case PlanStatus::kInvalid:
      return "invalid";
    case PlanStatus::kSolverFailed:
      return "solver_failed";
    case PlanStatus::kInfeasible:
      return "infeasible";
    case PlanStatus::kUnsafe:
      return "unsafe";
    case PlanStatus::kFeasible:
      return "feasible";
    case PlanStatus::kTimeout:
      return "timeout";
    case PlanStatus::kCollision:
      return "collision";
    case PlanStatus::kUnflyable:
      return "unflyable";
  }
  return "unknown";
}

std::string_view to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::kFeasible:
      return "feasible";
    case Verdict::kInfeasible:
      return "infeasible";
    case Verdict::kUndetermined:
      return "undetermined";
  }
  return "unknown";
}

std::optional<Verdict> verdict_from_string(std::string_view name) {
  for (Verdict v : {Verdict::kFeasible, Verdict::kInfeasible, Verdict::kUndetermined})
    if (to_string(v) == name) return v;
  return std::nullopt;
}

double Peak::excess() const {
  if (!limit) return 0.0;
  return minimum ? *limit - value : value - *limit;
}

const Peak* FeasibilityReport::find(std::string_view quantity) const {
  for (const Peak& peak : peaks)
    if (peak.quantity == quantity) return &peak;
  return nullptr;
}

const Peak* FeasibilityReport::worst() const {
  const Peak* worst = nullptr;
  double worst_ratio = -std::numeric_limits<double>::infinity();
  for (const Peak& peak : peaks) {
    if (!peak.limit) continue;
    const double ratio = peak.excess() / std::max(std::abs(*peak.limit), 1e-12);
    if (ratio > worst_ratio) {
      worst_ratio = ratio;
      worst = &peak;
    }
  }
  return worst;
}

namespace {

void write_feasibility(std::ostream& out, const FeasibilityReport& report) {
  out << "    feasibility: " << to_string(report.verdict) << " (" << report.samples
      << " flatness-map samples";
  if (report.free_fall_samples) out << ", " << report.free_fall_samples << " in free fall";
  if (report.yaw_singular_samples) out << ", " << report.yaw_singular_samples << " at the yaw singularity";
  out << ")";
  if (const Peak* worst = report.worst()) out << ", nearest limit: " << worst->quantity;
  out << "\n";
  if (report.applied_time_scale != 1.0)
    out << "      slowed by alpha = " << report.applied_time_scale << " to fit the limits\n";
  if (report.minimum_time_scale)
    out << "      minimal feasible time scale alpha* = " << *report.minimum_time_scale
        << (*report.minimum_time_scale < 1.0 ? " (it could fly faster)" : "") << "\n";
  for (const Peak& peak : report.peaks) {
    out << "      " << peak.quantity << " " << peak.value << " " << peak.unit << " at t = " << peak.time
        << " s";
    if (peak.limit) {
      out << ", limit " << (peak.minimum ? ">= " : "<= ") << *peak.limit << ": " << to_string(*peak.verdict);
      if (peak.verdict == Verdict::kInfeasible) out << " by " << peak.excess() << " " << peak.unit;
      if (peak.verdict == Verdict::kUndetermined) out << " (bound " << peak.bound << ")";
    }
    out << "\n";
  }
}

}  // namespace

std::string_view to_string(QpSolverKind kind) {
  switch (kind) {
    case QpSolverKind::kNone:
      return "none";
    case QpSolverKind::kActiveSet:
      return "active_set";
    case QpSolverKind::kIpopt:
      return "ipopt";
    case QpSolverKind::kBranchAndBound:
      return "branch_and_bound";
  }
  return "unknown";
}

std::string Plan::brief() const {
  std::ostringstream out;
  out << to_string(status);
  if (ok()) {
    out << ": " << vehicles.size() << " vehicle(s), cost " << cost << ", yaw cost " << yaw_cost
        << ", solved in " << solve_time_s * 1e3 << " ms";
  } else {
    out << ": " << message;
  }
  return out.str();
}

namespace {

void write_search(std::ostream& out, const char* label, const ObstacleSearch& s) {
  out << label << solvers::to_string(s.status) << ", cost " << s.cost << ", bound " << s.bound << ", gap "
      << 100 * s.gap << " %; " << s.nodes << " nodes, " << s.qp_iterations
      << " QP iterations, disjunctions added " << s.rounds << " time(s), " << s.disjunctions_used << " of "
      << s.disjunctions
      << (s.guarantee == Guarantee::kContinuous ? " interval disjunctions (continuous)"
                                                : " step disjunctions (samples)")
      << " used";
  if (s.split_rounds > 0)
    out << "; " << s.split_intervals << " interval(s) split where the hull held the plan back, over "
        << s.split_rounds << " round(s)";
  out << "\n"
      << "      T1 " << s.time_to_first_s * 1e3 << " ms, T_opt " << s.time_to_optimal_s * 1e3 << " ms, total "
      << s.time_s * 1e3 << " ms; n_c = " << s.n_c << " (7.9), n_b = " << s.n_b << " (7.10), "
      << s.face_binaries << " big-M binaries (7.5)\n";
}

}  // namespace

namespace {

// The segment-time optimisation's lines of Plan::report.
void write_segment_times(std::ostream& out, const SegmentTimeResult& times) {
  out << "    segment times (" << to_string(times.method) << "): cost " << times.initial_cost << " -> "
      << times.cost;
  if (times.time_penalty > 0.0)
    out << ", objective with time penalty " << times.time_penalty << ": " << times.initial_objective << " -> "
        << times.objective;
  out << " in " << times.iterations << " iteration(s), " << times.solves << " QP solves"
      << (times.converged ? "" : " (iteration limit: not converged)") << "\n      T =";
  for (double T : times.durations) out << " " << T;
  out << " s (from";
  for (double T : times.initial_durations) out << " " << T;
  out << ")\n";
}

// The §6.3.3 safety check's lines of Plan::report.
void write_safety(std::ostream& out, const SafetyReport& safety) {
  const SafetyCheck& chosen = safety.fallback_used ? *safety.fallback : safety.planned;
  out << "    safety (6.3.3): " << (chosen.safe() ? "within the thresholds" : "UNSAFE")
      << (safety.fallback_used ? " with the final velocity free (the keyframes' plan exceeded them)" : "")
      << "\n";
  for (const SafetyCheck* check : {&safety.planned, safety.fallback ? &*safety.fallback : nullptr})
    if (check)
      for (const std::string& reason : check->exceeded)
        out << "      " << (check == &safety.planned ? "planned: " : "fallback: ") << reason << "\n";
}

}  // namespace

std::string Plan::report() const {
  std::ostringstream out;
  out << brief() << "\n";
  for (const ValidationError& error : errors) out << "  " << to_string(error) << "\n";
  for (const ValidationError& warning : warnings) out << "  warning: " << to_string(warning) << "\n";
  for (const VehiclePlan& vehicle : vehicles) {
    const PiecewisePolynomial& x = vehicle.axis(Axis::kX);
    out << "  " << vehicle.id << " (" << vehicle.model << "): " << x.segment_count()
        << " segment(s), t = " << vehicle.start_time() << " .. " << vehicle.end_time() << " s, cost "
        << vehicle.cost << ", yaw cost " << vehicle.yaw_cost << "\n";
    const ConstraintViolations& v = vehicle.constraint_violation;
    const std::pair<const char*, const std::optional<double>*> kinds[] = {
        {"corridor", &v.corridor},
        {"polytope", &v.polytope},
        {"derivative bound", &v.derivative_bound},
        {"motion limit (fraction of the limit)", &v.motion_limit}};
    for (const auto& [name, worst] : kinds)
      if (*worst) out << "    worst " << name << " violation (dense check): " << **worst << "\n";
    if (const auto& i = vehicle.intercept)
      out << "    intercept at t = " << i->time << " s, the target at (" << i->position[0] << ", "
          << i->position[1] << ", " << i->position[2] << ") m, position cost " << i->cost << " ("
          << i->evaluations << " evaluations)\n";
    if (const auto& c = vehicle.continuous)
      out << "    continuous constraints: certified excess " << c->certified_excess << " (control points, "
          << c->intervals << " sub-interval(s), " << c->rounds << " refinement round(s))\n";
    if (const auto& times = vehicle.segment_times) write_segment_times(out, *times);
    if (const auto& safety = vehicle.safety) write_safety(out, *safety);
    if (const auto& s = vehicle.obstacle_search) write_search(out, "    obstacles: ", *s);
    if (const auto& c = vehicle.clearance) {
      out << "    clearance (FCL, vehicle " << geometry::to_string(c->shape) << "): ";
      if (c->collision)
        out << "COLLISION with \"" << c->collision_obstacle << "\" at t = " << c->collision_time << " s";
      else
        out << c->clearance << " m from \"" << c->obstacle << "\" at t = " << c->time << " s, at least "
            << std::max(c->lower_bound, c->certified) << " m everywhere";
      out << " (" << c->samples << " samples every " << c->spacing * 1e3 << " ms)\n";
    }
    if (const auto& report = vehicle.feasibility) write_feasibility(out, *report);
  }
  if (team) {
    out << "  team: "
        << (team->joint ? "planned as one problem" : "each vehicle's own optimum keeps every rule")
        << ", weighted cost (7.7) " << team->weighted_cost << "\n";
    if (team->search) write_search(out, "    search: ", *team->search);
    if (team->joint)
      out << "      n_b = " << team->n_b_obstacles << " (obstacles) + " << team->n_b_vehicles << " (pairs); "
          << team->pair_steps << " (pair, step) disjunctions, " << team->refined_steps
          << " refinement time(s) added\n";
    for (const PairSeparation& p : team->pairs)
      out << "    " << p.a << " / " << p.b << ": " << (p.collision ? "COLLISION, " : "") << "distance "
          << p.distance << " m at t = " << p.distance_time << " s (at least " << p.distance_bound
          << " m), rule slack " << p.slack << " m at t = " << p.slack_time << " s (rule: side by side "
          << p.rule.horizontal << ", " << p.a << " below " << p.rule.a_below_b << ", " << p.b << " below "
          << p.rule.b_below_a << " m)\n";
  }
  if (ok()) {
    out << "  " << statistics.variables << " variables, " << statistics.constraints
        << " equality constraints, " << statistics.factorizations << " factorisation(s), KKT residual "
        << statistics.kkt_residual << "\n";
    if (statistics.inequalities > 0)
      out << "  " << statistics.inequalities << " sampled inequalities, " << statistics.active_constraints
          << " active, " << statistics.qp_iterations << " QP iterations\n";
  }
  return out.str();
}

Eigen::Vector3d VehiclePlan::derivative(double t, int order) const {
  return {axis(Axis::kX).evaluate(t, order), axis(Axis::kY).evaluate(t, order),
          axis(Axis::kZ).evaluate(t, order)};
}

Eigen::MatrixX3d VehiclePlan::sample(const Eigen::VectorXd& times, int order) const {
  Eigen::MatrixX3d values(times.size(), 3);
  for (Eigen::Index i = 0; i < times.size(); ++i) values.row(i) = derivative(times[i], order).transpose();
  return values;
}

Eigen::VectorXd VehiclePlan::sample_yaw(const Eigen::VectorXd& times, int order) const {
  Eigen::VectorXd values(times.size());
  for (Eigen::Index i = 0; i < times.size(); ++i) values[i] = yaw(times[i], order);
  return values;
}

VehiclePlan time_scaled(const VehiclePlan& plan, double alpha, std::optional<double> about) {
  if (!(alpha > 0.0) || !std::isfinite(alpha))
    throw std::invalid_argument("time_scaled: the time scale must be positive and finite");
  VehiclePlan scaled = plan;
  const double origin = about.value_or(plan.start_time());
  for (PiecewisePolynomial& axis : scaled.axes) axis = time_scaled(axis, alpha, origin);
  scaled.cost = 0.0;
  for (int axis = 0; axis < 3; ++axis) scaled.cost += scaled.axes[axis].cost();
  scaled.yaw_cost = scaled.axis(Axis::kYaw).cost();
  // Corridors and polytopes constrain the path, which time scaling keeps: their dense check
  // still holds. Derivative bounds scale by α⁻ᵈ: that check no longer applies, nor does the
  // motion limits' (slower keeps them, as their sets hold rest and hover; faster need not).
  scaled.constraint_violation.derivative_bound.reset();
  scaled.constraint_violation.motion_limit.reset();
  scaled.feasibility.reset();
  scaled.safety.reset();
  scaled.clearance.reset();  // obstacles may move: the check belongs to the times it was made at
  return scaled;
}

void SolveStatistics::add(const SolveStatistics& part) {
  variables += part.variables;
  constraints += part.constraints;
  factorizations += part.factorizations;
  refinement_steps = std::max(refinement_steps, part.refinement_steps);
  kkt_residual = std::max(kkt_residual, part.kkt_residual);
  inequalities += part.inequalities;
  active_constraints += part.active_constraints;
  qp_iterations += part.qp_iterations;
  reused_solutions += part.reused_solutions;
  if (part.qp_solver != QpSolverKind::kNone) qp_solver = part.qp_solver;
}

}  // namespace snapplan::planner
