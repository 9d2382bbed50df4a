#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/validation.h"

#include "obstacle_avoidance.h"
#include "snapplan/planner/analysis/clearance_check.h"
#include "snapplan/planner/formulation/joint_position_qp.h"

#include "snapplan/planner/analysis/feasibility.h"
#include "snapplan/planner/formulation/inequality_constraints.h"
#include "snapplan/planner/formulation/min_snap_problem.h"
#include "snapplan/planner/formulation/nondimensional.h"
#include "snapplan/planner/polynomial/polynomial_scaling.h"
#include "snapplan/planner/segment_times.h"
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
  return "vehicle \"" + vehicle.id + "\", axis " + axis_name(axis) +
         ": coefficients overflowed when mapped back to real units";
}

constexpr size_t kCachedSolutions = 64;

// Solves the axes in `axes` (which share a pattern and k) of one vehicle directly — or, when
// every one of them maps to a nondimensional problem solved before, maps the stored
// solutions: the spatial (and temporal) scaling fast path of §6.2.2.
bool solve_axis_group(const Vehicle& vehicle, const std::vector<int>& axes, const Basis& basis,
                      const NondimensionalFrame& frame, solvers::EqualityQpSolver& solver,
                      std::vector<KeyframePlanner::CachedSolution>* cache,
                      std::vector<AxisCoefficients>& solutions, SolveStatistics& statistics,
                      std::string& message) {
  const auto& keyframes = vehicle.keyframes;
  const int k = basis.minimized_derivative(axes.front());
  const auto legendre = LegendreBasis::get(basis.coefficients, k);
  const int count = static_cast<int>(axes.size());
  std::vector<KeyframePlanner::CachedSolution> keys(count);
  std::vector<const Eigen::VectorXd*> cached(count, nullptr);
  for (int a = 0; a < count; ++a) {
    keys[a] = {basis.coefficients,
               k,
               frame.durations,
               fixed_pattern(keyframes, axes[a]),
               frame.fixed_values(keyframes, axes[a]),
               {}};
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
  statistics.kkt_residual =
      std::max({statistics.kkt_residual, result.stationarity_residual, result.feasibility_residual});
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

// The trajectories of a vehicle (every axis solved) with their costs: no reports yet.
VehiclePlan trajectory_plan(const Vehicle& vehicle, const Basis& basis,
                            std::vector<AxisCoefficients> solutions) {
  std::vector<double> knots;
  for (const Keyframe& keyframe : vehicle.keyframes) knots.push_back(keyframe.time);
  VehiclePlan plan;
  plan.id = vehicle.id;
  plan.model = vehicle.model;
  plan.parameters = vehicle.parameters;
  for (int axis = 0; axis < kAxisCount; ++axis)
    plan.axes.emplace_back(LegendreBasis::get(basis.coefficients, basis.minimized_derivative(axis)), knots,
                           std::move(solutions[axis]));
  for (int axis = 0; axis < 3; ++axis) plan.cost += plan.axes[axis].cost();
  plan.yaw_cost = plan.axis(Axis::kYaw).cost();
  return plan;
}

// What the joint solve of a vehicle's position gives back besides its axes: the status, the
// reason when it failed, the obstacle search's report, and this solve's statistics.
struct JointSolution {
  PlanStatus status = PlanStatus::kOptimal;
  std::string message;  // set when the status is a failure
  std::optional<ObstacleSearch> search;
  SolveStatistics statistics;
};

// x, y and z of a vehicle with inequalities, as one QP (joint_position_qp.h), or with
// obstacles as our branch and bound over it (obstacle_avoidance.h). `solutions` holds yaw
// already and gets x, y, z: the search's incumbents go to options.on_incumbent as whole
// trajectories.
JointSolution solve_position_jointly(const Problem& problem, const Vehicle& vehicle, size_t index,
                                     const NondimensionalFrame& frame, const PlanOptions& options,
                                     std::vector<AxisCoefficients>& solutions) {
  JointSolution out;
  SolveStatistics& statistics = out.statistics;
  std::string& message = out.message;
  std::optional<ObstacleSearch>& search = out.search;
  const Basis& basis = problem.basis;
  const JointPositionQp joint(vehicle, index, basis, frame);
  auto map_back = [&](const Eigen::VectorXd& primal, std::vector<AxisCoefficients>& axes) {
    for (int a = 0; a < 3; ++a)
      if (!frame.map_back(*LegendreBasis::get(basis.coefficients, basis.minimize_derivative),
                          primal.segment(a * joint.block(), joint.block()), a, axes[a]))
        return a;
    return -1;
  };
  Eigen::VectorXd primal;
  if (!problem.obstacles.empty()) {
    ObstacleIncumbent stream;
    if (options.on_incumbent)
      stream = [&, number = 0](const Eigen::VectorXd& candidate, double, double bound) mutable {
        std::vector<AxisCoefficients> axes = solutions;
        if (map_back(candidate, axes) >= 0) return;
        IncumbentPlan incumbent{index, ++number, trajectory_plan(vehicle, basis, std::move(axes)), bound};
        const double nondimensional =
            joint.nondimensional_cost(candidate);  // the plan's units: a positive factor
        if (nondimensional > 0.0) incumbent.bound *= incumbent.plan.cost / nondimensional;
        options.on_incumbent(incumbent);
      };
    ObstacleSearchOutcome outcome = ObstacleAvoidance(problem, vehicle, joint, options).solve(stream);
    statistics.add(outcome.statistics);
    search = std::move(outcome.search);
    out.status = outcome.status;
    if (outcome.primal.size() == 0) {
      message = std::move(outcome.message);
      return out;
    }
    primal = std::move(outcome.primal);
  } else {
    const bool use_ipopt = joint.uses_ipopt(options.backend);
    const solvers::QpResult result = joint.solve(options.backend);
    statistics.qp_solver = use_ipopt ? QpSolverKind::kIpopt : QpSolverKind::kActiveSet;
    statistics.variables += 3 * joint.block();
    statistics.constraints += static_cast<int>(joint.qp().equality_values.size());
    statistics.inequalities += static_cast<int>(joint.qp().inequality_values.size());
    statistics.active_constraints += static_cast<int>(result.active_set.size());
    statistics.qp_iterations += result.iterations;
    statistics.kkt_residual =
        std::max({statistics.kkt_residual, result.stationarity_residual, result.primal_residual});
    if (result.status == solvers::QpStatus::kInfeasible) {
      message = "vehicle \"" + vehicle.id + "\": the constraints cannot all hold; ";
      message += result.infeasible_constraint >= 0
                     ? "the conflict was proved at " + joint.description(result.infeasible_constraint)
                     : std::string("the keyframe conditions themselves conflict");
      if (use_ipopt) message += " (Ipopt: local infeasibility, no single culprit)";
      out.status = PlanStatus::kInfeasible;
      return out;
    }
    if (!result.optimal()) {
      message = "vehicle \"" + vehicle.id + "\": " + result.brief();
      out.status = PlanStatus::kSolverFailed;
      return out;
    }
    primal = result.primal;
  }
  if (const int axis = map_back(primal, solutions); axis >= 0) {
    message = overflow_message(vehicle, axis);
    out.status = PlanStatus::kSolverFailed;
    return out;
  }
  if (search) {  // nondimensional cost and bound to the plan's units: the same positive factor
    const double nondimensional = joint.nondimensional_cost(primal);
    const double real = trajectory_plan(vehicle, basis, solutions).cost;
    const double factor = nondimensional > 0.0 ? real / nondimensional : 1.0;
    search->cost = real;
    search->bound *= factor;
  }
  return out;
}

}  // namespace

// Variables are segment-major and constraints join neighbouring segments: a chain.
KeyframePlanner::KeyframePlanner(PlanOptions options)
    : options_(options),
      position_solver_({.ordering = solvers::KktOrdering::kBanded}),
      yaw_solver_({.ordering = solvers::KktOrdering::kBanded}) {}

Plan plan_keyframes(const Problem& problem, const PlanOptions& options) {
  return KeyframePlanner(options).plan(problem);
}

PlanStatus KeyframePlanner::plan_vehicle(const Problem& problem, size_t index, const Vehicle& given,
                                         VehiclePlan& vehicle_plan, Plan& plan) {
  // With segment-time optimisation (§6.2.1, (6.6)) the vehicle is planned at its optimised times.
  std::optional<SegmentTimeResult> segment_times;
  Vehicle timed;
  if (problem.time.optimize) {
    timed = initial_timing(given, problem.time);
    SegmentTimeOptions time_options = segment_time_options(problem.time);
    time_options.backend = options_.backend;
    SegmentTimeOutcome outcome = optimize_segment_times(timed, index, problem.basis, time_options);
    if (!outcome.ok()) {
      plan.message = outcome.message;
      return outcome.status;
    }
    timed = with_durations(timed, outcome.result.durations, problem.time.time_penalty == 0.0);
    segment_times = std::move(outcome.result);
  }
  const Vehicle& vehicle = problem.time.optimize ? timed : given;
  const auto& keyframes = vehicle.keyframes;
  NondimensionalFrame frame(keyframes);
  const bool joint = vehicle.has_inequalities() || !problem.obstacles.empty();
  if (joint) frame.share_position_scale();
  std::vector<AxisCoefficients> solutions(kAxisCount);

  // Yaw first (its own k, always direct): the obstacle search's incumbents are then whole
  // trajectories. Position: one joint QP when inequalities or obstacles couple the axes;
  // otherwise the direct solve, with axes grouped by fixed pattern (axes sharing one share a
  // factorisation).
  std::vector<std::vector<int>> groups{{static_cast<int>(Axis::kYaw)}};
  if (!joint) {
    const auto position_groups = position_axes_by_pattern(keyframes);
    groups.insert(groups.end(), position_groups.begin(), position_groups.end());
  }
  for (const auto& group : groups) {
    solvers::EqualityQpSolver& solver =
        group.front() == static_cast<int>(Axis::kYaw) ? yaw_solver_ : position_solver_;
    if (!solve_axis_group(vehicle, group, problem.basis, frame, solver,
                          options_.reuse_solutions ? &cache_ : nullptr, solutions, plan.statistics,
                          plan.message))
      return PlanStatus::kSolverFailed;
  }
  std::optional<ObstacleSearch> search;
  PlanStatus status = PlanStatus::kOptimal;
  if (joint) {
    JointSolution solved = solve_position_jointly(problem, vehicle, index, frame, options_, solutions);
    plan.statistics.add(solved.statistics);
    if (!solved.message.empty()) plan.message = std::move(solved.message);
    search = std::move(solved.search);
    status = solved.status;
    if (status != PlanStatus::kOptimal && status != PlanStatus::kFeasible && status != PlanStatus::kTimeout)
      return status;
    if (options_.interrupted && options_.interrupted()) return PlanStatus::kSolverFailed;  // plan() says why
  }
  vehicle_plan = trajectory_plan(vehicle, problem.basis, std::move(solutions));
  vehicle_plan.segment_times = std::move(segment_times);
  if (vehicle.has_inequalities())
    vehicle_plan.constraint_violation =
        dense_violation(point_constraints(vehicle, index), vehicle_plan, options_.check_points_per_segment);
  vehicle_plan.obstacle_search = std::move(search);
  if (!problem.obstacles.empty()) {
    vehicle_plan.clearance = check_clearance(problem, vehicle, vehicle_plan);
    if (vehicle_plan.clearance->collision) status = PlanStatus::kCollision;
  }
  if (options_.feasibility)
    vehicle_plan.feasibility = analyze_feasibility(vehicle_plan, vehicle_model(vehicle));
  return status;
}

namespace {

std::string collision_reason(const Vehicle& vehicle, const ClearanceReport& c) {
  std::ostringstream reason;
  reason << "vehicle \"" << vehicle.id << "\" collides with obstacle \"" << c.collision_obstacle
         << "\" at t = " << c.collision_time
         << " s between the collision time steps: use more collision.steps_per_segment or "
         << "a larger collision.margin";
  return reason.str();
}

bool has_trajectory(PlanStatus status) {
  return status == PlanStatus::kOptimal || status == PlanStatus::kFeasible || status == PlanStatus::kTimeout;
}

// The status and message of a plan whose every vehicle has a trajectory: a collision first
// (never returned as a plan: the file keeps it for diagnosis), then unsafe, then a search
// stopped by a limit, else the optimum.
void conclude(const Problem& problem, const std::string& collision, bool unsafe, PlanStatus searched,
              Plan& plan) {
  if (!collision.empty()) {
    plan.status = PlanStatus::kCollision;
    plan.message = collision;
    return;
  }
  if (unsafe) {
    plan.status = PlanStatus::kUnsafe;
    plan.message =
        "the plan exceeds the safety thresholds, and so does its fallback with the final velocity free "
        "(thesis 6.3.3): keep the current plan";
    return;
  }
  plan.status = searched;
  if (searched != PlanStatus::kOptimal) {
    plan.message = searched == PlanStatus::kTimeout
                       ? "the obstacle search ran out of time: the best plan found, with its gap"
                       : "the obstacle search stopped at its node limit: the best plan found, with its gap";
    return;
  }
  plan.message = !problem.obstacles.empty()
                     ? "optimum around the obstacles (branch and bound, within its gap)"
                 : plan.statistics.inequalities > 0 ? "unique optimum of the inequality-constrained problem"
                                                    : "unique optimum of the equality-constrained problem";
  if (plan.statistics.reused_solutions > 0)
    plan.message += "; " + std::to_string(plan.statistics.reused_solutions) +
                    " axis solution(s) mapped from an earlier nondimensional solve (spatial scaling, §6.2.2)";
}

}  // namespace

bool KeyframePlanner::apply_safety_check(const Problem& problem, size_t index, const Vehicle& vehicle,
                                         VehiclePlan& vehicle_plan, Plan& plan) {
  // §6.3.3: an unsafe plan is tried again with the final velocity free (a lower cost,
  // possibly safe); if that is unsafe too the vehicle keeps its current plan.
  SafetyReport safety{check_safety(vehicle_plan, vehicle.safety), std::nullopt, false};
  const Vehicle relaxed = with_final_velocity_free(vehicle);
  if (!safety.planned.safe() && relaxed.keyframes.back().fixed != vehicle.keyframes.back().fixed) {
    VehiclePlan fallback;
    if (has_trajectory(plan_vehicle(problem, index, relaxed, fallback, plan))) {
      safety.fallback = check_safety(fallback, vehicle.safety);
      if (safety.fallback->safe()) {
        vehicle_plan = std::move(fallback);
        safety.fallback_used = true;
      }
    }
  }
  const bool unsafe = !(safety.fallback_used || safety.planned.safe());
  vehicle_plan.safety = std::move(safety);
  return unsafe;
}

std::string KeyframePlanner::fit_limits(const Problem& problem, const Vehicle& vehicle,
                                        VehiclePlan& vehicle_plan) {
  const bool checked = vehicle_plan.clearance.has_value();
  fit_to_limits(vehicle_plan, vehicle_model(vehicle));
  if (!checked || vehicle_plan.clearance) return {};
  // Slowed: check again where the obstacles are then.
  vehicle_plan.clearance = check_clearance(problem, vehicle, vehicle_plan);
  if (!vehicle_plan.clearance->collision) return {};
  return "vehicle \"" + vehicle.id + "\" slowed to fit its limits collides with obstacle \"" +
         vehicle_plan.clearance->collision_obstacle + "\" (moving obstacles are elsewhere then)";
}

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
  bool unsafe = false;
  std::string collision;                       // the first vehicle whose shape hits an obstacle
  PlanStatus searched = PlanStatus::kOptimal;  // kFeasible or kTimeout when a search limit stopped a proof
  auto interrupted = [&] { return options_.interrupted && options_.interrupted(); };
  for (size_t index = 0; index < problem.vehicles.size(); ++index) {
    const Vehicle& vehicle = problem.vehicles[index];
    VehiclePlan vehicle_plan;
    const PlanStatus status =
        interrupted() ? PlanStatus::kSolverFailed : plan_vehicle(problem, index, vehicle, vehicle_plan, plan);
    if (interrupted()) {
      plan.status = PlanStatus::kSolverFailed;
      plan.message = "interrupted";
      plan.vehicles.clear();
      return plan;
    }
    if (status == PlanStatus::kFeasible || status == PlanStatus::kTimeout) {
      if (searched != PlanStatus::kTimeout) searched = status;
    } else if (status == PlanStatus::kCollision) {
      if (collision.empty()) collision = collision_reason(vehicle, *vehicle_plan.clearance);
    } else if (status != PlanStatus::kOptimal) {
      plan.status = status;
      plan.vehicles.clear();
      return plan;
    }
    if (vehicle.safety.any()) unsafe |= apply_safety_check(problem, index, vehicle, vehicle_plan, plan);
    if (options_.fit_limits)
      if (std::string slowed = fit_limits(problem, vehicle, vehicle_plan);
          !slowed.empty() && collision.empty())
        collision = std::move(slowed);
    plan.cost += vehicle_plan.cost;
    plan.yaw_cost += vehicle_plan.yaw_cost;
    plan.vehicles.push_back(std::move(vehicle_plan));
  }
  plan.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  conclude(problem, collision, unsafe, searched, plan);
  return plan;
}

}  // namespace snapplan::planner
