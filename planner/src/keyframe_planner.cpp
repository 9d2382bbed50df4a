#include "snapplan/planner/keyframe_planner.h"

#include "snapplan/planner/min_snap_problem.h"
#include "snapplan/planner/scaling.h"
#include "snapplan/solvers/equality_qp.h"

#include <chrono>
#include <cmath>
#include <sstream>

namespace snapplan::planner {

AxisScaling axis_scaling(const std::vector<Keyframe>& keyframes, int axis, double time_unit) {
  AxisScaling scaling;
  for (const Keyframe& keyframe : keyframes)
    if (keyframe.fixed[axis][0]) {
      scaling.shift = *keyframe.fixed[axis][0];
      break;
    }
  double magnitude = 0.0;
  for (const Keyframe& keyframe : keyframes)
    for (int order = 0; order <= kMaxFixedOrder; ++order)
      if (const auto& value = keyframe.fixed[axis][order])
        magnitude = std::max(magnitude, std::abs(*value - (order == 0 ? scaling.shift : 0.0)) *
                                            integer_power(time_unit, order));
  scaling.scale = magnitude > 0.0 ? magnitude : 1.0;
  return scaling;
}

namespace {

struct AxisSolution {
  std::vector<Eigen::VectorXd> coefficients;  // real units, per segment
};

// Solves the axes in `axes` (which share a pattern and k) of one vehicle.
bool solve_axis_group(const Vehicle& vehicle, const std::vector<int>& axes, const Basis& basis,
                      double time_unit, solvers::EqualityQpSolver& solver,
                      std::vector<AxisSolution>& solutions, SolveStatistics& statistics,
                      std::string& message) {
  const auto& keyframes = vehicle.keyframes;
  const int m = static_cast<int>(keyframes.size()) - 1;
  const int k = basis.minimized_derivative(axes.front());
  const int n = basis.coefficients;
  std::vector<double> durations(m);
  for (int w = 0; w < m; ++w) durations[w] = (keyframes[w + 1].time - keyframes[w].time) / time_unit;
  const MinSnapProblem problem(LegendreBasis::get(n, k), durations,
                               fixed_pattern(keyframes, axes.front()));

  const int count = static_cast<int>(axes.size());
  std::vector<AxisScaling> scalings(count);
  Eigen::MatrixXd values(problem.constraint_count(), count);
  for (int a = 0; a < count; ++a) {
    scalings[a] = axis_scaling(keyframes, axes[a], time_unit);
    std::vector<FixedValues> fixed(keyframes.size());
    for (size_t i = 0; i < keyframes.size(); ++i)
      for (int order = 0; order <= kMaxFixedOrder; ++order)
        if (const auto& v = keyframes[i].fixed[axes[a]][order])
          fixed[i][order] = (*v - (order == 0 ? scalings[a].shift : 0.0)) *
                            integer_power(time_unit, order) / scalings[a].scale;
    values.col(a) = problem.constraint_values(fixed);
  }
  const Eigen::MatrixXd linear_costs = Eigen::MatrixXd::Zero(problem.variable_count(), count);
  const solvers::EqualityQpResult result =
      solver.solve(problem.hessian(), problem.constraint_matrix(), linear_costs, values);
  statistics.variables += problem.variable_count() * count;
  statistics.constraints += problem.constraint_count() * count;
  statistics.factorizations += 1;
  statistics.refinement_steps = std::max(statistics.refinement_steps, result.refinement_steps);
  statistics.kkt_residual = std::max(
      {statistics.kkt_residual, result.stationarity_residual, result.feasibility_residual});
  if (!result.optimal()) {
    message = "vehicle \"" + vehicle.id + "\", axis " + axis_name(axes.front()) + ": " + result.brief();
    return false;
  }
  for (int a = 0; a < count; ++a) {
    AxisSolution& solution = solutions[axes[a]];
    solution.coefficients.resize(m);
    for (int w = 0; w < m; ++w) {
      // The exact map back (6.5): w(t) = β₁ + β₂ w̃((t − t₀)/α).
      Eigen::VectorXd c = scaled_coefficients(problem.basis(), result.primal.col(a).segment(w * n, n), time_unit,
                                              scalings[a].scale, scalings[a].shift);
      if (!c.allFinite()) {
        message = "vehicle \"" + vehicle.id + "\", axis " + axis_name(axes[a]) +
                  ": coefficients overflowed when mapped back to real units";
        return false;
      }
      solution.coefficients[w] = std::move(c);
    }
  }
  return true;
}

}  // namespace

// Variables are segment-major and constraints join neighbouring segments: a chain.
KeyframePlanner::KeyframePlanner()
    : position_solver_({.ordering = solvers::KktOrdering::kBanded}),
      yaw_solver_({.ordering = solvers::KktOrdering::kBanded}) {}

Plan plan_keyframes(const Problem& problem) { return KeyframePlanner().plan(problem); }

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
  for (const Vehicle& vehicle : problem.vehicles) {
    const auto& keyframes = vehicle.keyframes;
    const int m = static_cast<int>(keyframes.size()) - 1;
    const double time_unit = 0.5 * (keyframes.back().time - keyframes.front().time) / m;  // α

    // Group the position axes by pattern; yaw (its own k) is always a group of its own.
    std::vector<std::vector<int>> groups;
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
    groups.push_back({static_cast<int>(Axis::kYaw)});

    std::vector<AxisSolution> solutions(kAxisCount);
    for (const auto& group : groups) {
      solvers::EqualityQpSolver& solver = group.front() == static_cast<int>(Axis::kYaw) ? yaw_solver_ : position_solver_;
      if (!solve_axis_group(vehicle, group, problem.basis, time_unit, solver, solutions,
                            plan.statistics, plan.message)) {
        plan.status = PlanStatus::kSolverFailed;
        plan.vehicles.clear();
        return plan;
      }
    }
    std::vector<double> knots;
    for (const Keyframe& keyframe : keyframes) knots.push_back(keyframe.time);
    VehiclePlan vehicle_plan{vehicle.id, vehicle.model, {}, 0.0, 0.0};
    for (int axis = 0; axis < kAxisCount; ++axis)
      vehicle_plan.axes.emplace_back(
          LegendreBasis::get(problem.basis.coefficients, problem.basis.minimized_derivative(axis)),
          knots, std::move(solutions[axis].coefficients));
    for (int axis = 0; axis < 3; ++axis) vehicle_plan.cost += vehicle_plan.axes[axis].cost();
    vehicle_plan.yaw_cost = vehicle_plan.axis(Axis::kYaw).cost();
    plan.cost += vehicle_plan.cost;
    plan.yaw_cost += vehicle_plan.yaw_cost;
    plan.vehicles.push_back(std::move(vehicle_plan));
  }
  plan.status = PlanStatus::kOptimal;
  plan.message = "unique optimum of the equality-constrained problem";
  plan.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return plan;
}

}  // namespace snapplan::planner
