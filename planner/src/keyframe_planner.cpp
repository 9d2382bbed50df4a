#include "snapplan/planner/keyframe_planner.h"

#include "snapplan/planner/inequality_constraints.h"
#include "snapplan/planner/min_snap_problem.h"
#include "snapplan/planner/nondimensional.h"
#include "snapplan/planner/scaling.h"
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/equality_qp.h"
#include "snapplan/solvers/ipopt_qp.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <sstream>

namespace snapplan::planner {

namespace {


std::string overflow_message(const Vehicle& vehicle, int axis) {
  return "vehicle \"" + vehicle.id + "\", axis " + axis_name(axis) + ": coefficients overflowed when mapped back to real units";
}

constexpr size_t kCachedSolutions = 64;


// Solves the axes in `axes` (which share a pattern and k) of one vehicle directly — or, when
// every one of them maps to a nondimensional problem solved before, maps the stored
// solutions: the spatial (and temporal) scaling fast path of §6.2.2.
bool solve_axis_group(const Vehicle& vehicle, const std::vector<int>& axes, const Basis& basis,
                      const NondimensionalFrame& frame, solvers::EqualityQpSolver& solver,
                      std::vector<KeyframePlanner::CachedSolution>* cache, std::vector<AxisCoefficients>& solutions,
                      SolveStatistics& statistics, std::string& message) {
  const auto& keyframes = vehicle.keyframes;
  const int k = basis.minimized_derivative(axes.front());
  const auto legendre = LegendreBasis::get(basis.coefficients, k);
  const int count = static_cast<int>(axes.size());
  std::vector<KeyframePlanner::CachedSolution> keys(count);
  std::vector<const Eigen::VectorXd*> cached(count, nullptr);
  for (int a = 0; a < count; ++a) {
    keys[a] = {basis.coefficients, k, frame.durations, fixed_pattern(keyframes, axes[a]),
               frame.fixed_values(keyframes, axes[a]), {}};
    if (!cache) continue;
    for (const auto& entry : *cache)
      if (entry.matches(keys[a])) cached[a] = &entry.solution;
  }
  if (cache && std::all_of(cached.begin(), cached.end(), [](const auto* c) { return c != nullptr; })) {
    for (int a = 0; a < count; ++a)
      if (!frame.map_back(*legendre, *cached[a], axes[a], solutions[axes[a]])) {
        message = overflow_message(vehicle, axes[a]);
        return false;
      }
    statistics.reused_solutions += count;
    return true;
  }
  const MinSnapProblem problem(legendre, frame.durations, keys.front().pattern);
  Eigen::MatrixXd values(problem.constraint_count(), count);
  for (int a = 0; a < count; ++a) values.col(a) = problem.constraint_values(keys[a].values);
  const Eigen::MatrixXd linear_costs = Eigen::MatrixXd::Zero(problem.variable_count(), count);
  const solvers::EqualityQpResult result =
      solver.solve(problem.hessian(), problem.constraint_matrix(), linear_costs, values);
  statistics.variables += problem.variable_count() * count;
  statistics.constraints += problem.constraint_count() * count;
  statistics.factorizations += 1;
  statistics.refinement_steps = std::max(statistics.refinement_steps, result.refinement_steps);
  statistics.kkt_residual = std::max({statistics.kkt_residual, result.stationarity_residual, result.feasibility_residual});
  if (!result.optimal()) {
    message = "vehicle \"" + vehicle.id + "\", axis " + axis_name(axes.front()) + ": " + result.brief();
    return false;
  }
  for (int a = 0; a < count; ++a) {
    if (!frame.map_back(problem.basis(), result.primal.col(a), axes[a], solutions[axes[a]])) {
      message = overflow_message(vehicle, axes[a]);
      return false;
    }
    if (cache) {
      if (cache->size() >= kCachedSolutions) cache->erase(cache->begin());
      keys[a].solution = result.primal.col(a);
      cache->push_back(std::move(keys[a]));
    }
  }
  return true;
}

// x, y and z of a vehicle with inequalities, as one dense QP: corridors and polytopes couple
// the axes. Variables [x̃; ỹ; z̃], each block as in MinSnapProblem; each sampled family (P)
// of inequality_constraints.h gives one row, mapped to nondimensional units: a real
// derivative r_a⁽ᵈ⁾ is β₂ α⁻ᵈ r̃_a⁽ᵈ⁾ (+ β₁ for d = 0).
PlanStatus solve_position_jointly(const Vehicle& vehicle, size_t index, const Basis& basis,
                                  const NondimensionalFrame& frame, const PlanOptions& options,
                                  std::vector<AxisCoefficients>& solutions, SolveStatistics& statistics,
                                  std::string& message) {
  const auto& keyframes = vehicle.keyframes;
  const auto legendre = LegendreBasis::get(basis.coefficients, basis.minimize_derivative);
  const int n = basis.coefficients;
  const int m = static_cast<int>(frame.durations.size());
  const int block = m * n;
  // Built sparse: the dense form of a long problem would not fit.
  std::vector<Eigen::Triplet<double, int>> hessian_entries, equality_entries, inequality_entries;
  std::vector<MinSnapProblem> axes;
  Eigen::VectorXd equality_values(0);
  int equalities = 0;
  for (int a = 0; a < 3; ++a) {
    axes.emplace_back(legendre, frame.durations, fixed_pattern(keyframes, a));
    const MinSnapProblem& axis = axes.back();
    for (int col = 0; col < axis.hessian().outerSize(); ++col)
      for (solvers::SparseMatrix::InnerIterator it(axis.hessian(), col); it; ++it)
        hessian_entries.emplace_back(a * block + static_cast<int>(it.row()), a * block + col, it.value());
    for (int col = 0; col < axis.constraint_matrix().outerSize(); ++col)
      for (solvers::SparseMatrix::InnerIterator it(axis.constraint_matrix(), col); it; ++it)
        equality_entries.emplace_back(equalities + static_cast<int>(it.row()), a * block + col, it.value());
    equality_values.conservativeResize(equalities + axis.constraint_count());
    equality_values.tail(axis.constraint_count()) = axis.constraint_values(frame.fixed_values(keyframes, a));
    equalities += axis.constraint_count();
  }
  const std::vector<PointConstraint> families = point_constraints(vehicle, index);
  std::vector<std::string> descriptions;
  std::vector<double> values;
  for (const PointConstraint& family : families) {
    const int w = family.segment;
    for (double t : constraint_sample_times(keyframes[w].time, keyframes[w + 1].time, family.samples)) {
      const double local = (t - keyframes[w].time) / frame.time_unit;
      const Eigen::RowVectorXd basis_row = legendre->row(local, frame.durations[w], family.derivative);
      const int row = static_cast<int>(values.size());
      double bound = family.bound;
      for (int a = 0; a < 3; ++a) {
        if (family.weights[a] == 0.0) continue;
        const AxisScaling& scaling = frame.axes[a];
        const double factor = family.weights[a] * scaling.scale * integer_power(frame.time_unit, -family.derivative);
        for (int i = 0; i < n; ++i)
          if (basis_row[i] != 0.0) inequality_entries.emplace_back(row, a * block + w * n + i, factor * basis_row[i]);
        if (family.derivative == 0) bound -= family.weights[a] * scaling.shift;
      }
      std::ostringstream description;
      description << family.source << " (" << family.side << ") at t = " << t << " s";
      descriptions.push_back(description.str());
      values.push_back(bound);
    }
  }
  solvers::SparseQp qp;
  qp.hessian.resize(3 * block, 3 * block);
  qp.hessian.setFromTriplets(hessian_entries.begin(), hessian_entries.end());
  qp.linear_cost = Eigen::VectorXd::Zero(3 * block);
  qp.equality_matrix.resize(equalities, 3 * block);
  qp.equality_matrix.setFromTriplets(equality_entries.begin(), equality_entries.end());
  qp.equality_values = equality_values;
  qp.inequality_matrix.resize(static_cast<int>(values.size()), 3 * block);
  qp.inequality_matrix.setFromTriplets(inequality_entries.begin(), inequality_entries.end());
  qp.inequality_values = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  // Our dense dual active-set method up to kDenseVariableLimit variables (its O(n³) set-up
  // costs ~0.7 s at 1200); beyond, unless forced, the sparse interior point of Ipopt.
  const bool use_ipopt = options.backend == QpBackend::kIpopt ||
                         (options.backend == QpBackend::kAuto && 3 * block > kDenseVariableLimit);
  const solvers::QpResult result = use_ipopt ? solvers::solve_with_ipopt(qp) : solvers::DualActiveSetQp().solve(qp.dense());
  statistics.qp_solver = use_ipopt ? "ipopt" : "active_set";
  statistics.variables += 3 * block;
  statistics.constraints += equalities;
  statistics.inequalities += static_cast<int>(values.size());
  statistics.active_constraints += static_cast<int>(result.active_set.size());
  statistics.qp_iterations += result.iterations;
  statistics.kkt_residual = std::max({statistics.kkt_residual, result.stationarity_residual, result.primal_residual});
  if (result.status == solvers::QpStatus::kInfeasible) {
    message = "vehicle \"" + vehicle.id + "\": the constraints cannot all hold; ";
    message += result.infeasible_constraint >= 0
                   ? "the conflict was proved at " + descriptions[result.infeasible_constraint]
                   : std::string("the keyframe conditions themselves conflict");
    if (use_ipopt) message += " (Ipopt: local infeasibility, no single culprit)";
    return PlanStatus::kInfeasible;
  }
  if (!result.optimal()) {
    message = "vehicle \"" + vehicle.id + "\": " + result.brief();
    return PlanStatus::kSolverFailed;
  }
  for (int a = 0; a < 3; ++a)
    if (!frame.map_back(*legendre, result.primal.segment(a * block, block), a, solutions[a])) {
      message = overflow_message(vehicle, a);
      return PlanStatus::kSolverFailed;
    }
  return PlanStatus::kOptimal;
}

}  // namespace

// Variables are segment-major and constraints join neighbouring segments: a chain.
KeyframePlanner::KeyframePlanner(PlanOptions options)
    : options_(options),
      position_solver_({.ordering = solvers::KktOrdering::kBanded}),
      yaw_solver_({.ordering = solvers::KktOrdering::kBanded}) {}

Plan plan_keyframes(const Problem& problem, const PlanOptions& options) { return KeyframePlanner(options).plan(problem); }

Plan KeyframePlanner::plan(const Problem& problem) {
  const auto start = std::chrono::steady_clock::now();
  Plan plan;
  plan.basis = problem.basis;
  plan.errors = validate(problem);
  if (!plan.errors.empty()) {
    plan.status = PlanStatus::kInvalid;
    plan.message = std::to_string(plan.errors.size()) + " validation error(s)";
    return plan;
  }
  for (size_t index = 0; index < problem.vehicles.size(); ++index) {
    const Vehicle& vehicle = problem.vehicles[index];
    const auto& keyframes = vehicle.keyframes;
    NondimensionalFrame frame(keyframes);
    if (vehicle.has_inequalities()) frame.share_position_scale();
    std::vector<AxisCoefficients> solutions(kAxisCount);

    // Position: one joint QP when inequalities couple the axes; otherwise the direct solve,
    // with axes grouped by fixed pattern (axes sharing one share a factorisation).
    std::vector<std::vector<int>> groups;
    if (vehicle.has_inequalities()) {
      const PlanStatus status =
          solve_position_jointly(vehicle, index, problem.basis, frame, options_, solutions, plan.statistics, plan.message);
      if (status != PlanStatus::kOptimal) {
        plan.status = status;
        plan.vehicles.clear();
        return plan;
      }
    } else {
      std::vector<FixedPattern> group_patterns;
      for (int axis = 0; axis < 3; ++axis) {
        const FixedPattern pattern = fixed_pattern(keyframes, axis);
        size_t g = 0;
        while (g < groups.size() && group_patterns[g] != pattern) ++g;
        if (g == groups.size()) {
          groups.emplace_back();
          group_patterns.push_back(pattern);
        }
        groups[g].push_back(axis);
      }
    }
    groups.push_back({static_cast<int>(Axis::kYaw)});  // yaw: its own k, always direct

    for (const auto& group : groups) {
      solvers::EqualityQpSolver& solver = group.front() == static_cast<int>(Axis::kYaw) ? yaw_solver_ : position_solver_;
      if (!solve_axis_group(vehicle, group, problem.basis, frame, solver, options_.reuse_solutions ? &cache_ : nullptr,
                            solutions, plan.statistics, plan.message)) {
        plan.status = PlanStatus::kSolverFailed;
        plan.vehicles.clear();
        return plan;
      }
    }
    std::vector<double> knots;
    for (const Keyframe& keyframe : keyframes) knots.push_back(keyframe.time);
    VehiclePlan vehicle_plan{vehicle.id, vehicle.model, {}, 0.0, 0.0, {}};
    for (int axis = 0; axis < kAxisCount; ++axis)
      vehicle_plan.axes.emplace_back(
          LegendreBasis::get(problem.basis.coefficients, problem.basis.minimized_derivative(axis)),
          knots, std::move(solutions[axis]));
    for (int axis = 0; axis < 3; ++axis) vehicle_plan.cost += vehicle_plan.axes[axis].cost();
    vehicle_plan.yaw_cost = vehicle_plan.axis(Axis::kYaw).cost();
    if (vehicle.has_inequalities())
      vehicle_plan.constraint_violation =
          dense_violation(point_constraints(vehicle, index), vehicle_plan, options_.check_points_per_segment);
    plan.cost += vehicle_plan.cost;
    plan.yaw_cost += vehicle_plan.yaw_cost;
    plan.vehicles.push_back(std::move(vehicle_plan));
  }
  plan.status = PlanStatus::kOptimal;
  plan.message = plan.statistics.inequalities > 0 ? "unique optimum of the inequality-constrained problem"
                                                  : "unique optimum of the equality-constrained problem";
  if (plan.statistics.reused_solutions > 0)
    plan.message += "; " + std::to_string(plan.statistics.reused_solutions) +
                    " axis solution(s) mapped from an earlier nondimensional solve (spatial scaling, §6.2.2)";
  plan.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return plan;
}

}  // namespace snapplan::planner
