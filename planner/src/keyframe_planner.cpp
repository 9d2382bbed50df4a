#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/intercept.h"
#include "snapplan/planner/model/attitude.h"
#include "snapplan/planner/model/target.h"
#include "snapplan/planner/model/validation.h"
#include "snapplan/planner/model/yaw.h"

#include "collision_avoidance.h"
#include "snapplan/planner/analysis/clearance_check.h"
#include "snapplan/planner/analysis/separation_check.h"
#include "snapplan/planner/formulation/joint_position_qp.h"

#include "snapplan/planner/analysis/feasibility.h"
#include "snapplan/planner/formulation/inequality_constraints.h"
#include "snapplan/planner/formulation/min_snap_problem.h"
#include "snapplan/planner/formulation/motion_limits.h"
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

// How the continuous families are refined, and when a solve is to stop (the plan's interruption).
RefinementOptions refinement_of(const PlanOptions& options) {
  return {options.continuous_tolerance, options.continuous_rounds, options.continuous_max_rows,
          options.interrupted};
}

// Adds the wall-clock time of its scope to `total` (a PhaseTimes field).
class PhaseTimer {
 public:
  explicit PhaseTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~PhaseTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

// f() with its wall-clock time added to `total`: a constructed object timed where it is declared.
template <typename F>
auto timed(double& total, F f) {
  PhaseTimer timer(total);
  return f();
}

std::string overflow_message(const Vehicle& vehicle, int axis) {
  return "vehicle \"" + vehicle.id + "\", axis " + axis_name(axis) +
         ": coefficients overflowed when mapped back to real units";
}

constexpr size_t kCachedSolutions = 64;
// The cache holds at most this many bytes, and no entry above an eighth of it (about 20 000
// segments: a single plan longer than that is not worth keeping whole for a repeat).
constexpr size_t kCachedBytes = size_t{32} << 20;

// Solves the axes in `axes` (which share a pattern and k) of one vehicle directly — or, when
// every one of them maps to a nondimensional problem solved before, maps the stored
// solutions: the spatial (and temporal) scaling fast path of §6.2.2.
bool solve_axis_group(const Vehicle& vehicle, const std::vector<int>& axes, const Basis& basis,
                      const NondimensionalFrame& frame, DirectMinSnapSolver& solver,
                      std::vector<KeyframePlanner::CachedSolution>* cache,
                      std::vector<AxisCoefficients>& solutions, SolveStatistics& statistics, double& build_s,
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
  std::vector<const std::vector<FixedValues>*> fixed;
  for (const auto& key : keys) fixed.push_back(&key.values);
  const bool solved = solver.solve(legendre, frame.durations, keys.front().pattern, fixed, &build_s);
  statistics.variables += static_cast<int>(frame.durations.size()) * basis.coefficients * count;
  statistics.constraints += solver.conditions() * count;
  statistics.factorizations += 1;
  statistics.refinement_steps = std::max(statistics.refinement_steps, solver.refinement_steps());
  statistics.kkt_residual = std::max(statistics.kkt_residual, solver.residual());
  if (!solved) {
    message = "vehicle \"" + vehicle.id + "\", axis " + axis_name(axes.front()) + ": " + solver.message();
    return false;
  }
  const Eigen::MatrixXd& coefficients = solver.coefficients();
  for (int a = 0; a < count; ++a) {
    if (!frame.map_back(*legendre, coefficients.col(a), axes[a], solutions[axes[a]])) {
      message = overflow_message(vehicle, axes[a]);
      return false;
    }
    if (cache) {
      const size_t bytes = keys[a].bytes() + static_cast<size_t>(coefficients.rows()) * sizeof(double);
      if (bytes > kCachedBytes / 8) continue;
      keys[a].solution = coefficients.col(a);
      size_t held = bytes;
      for (const auto& entry : *cache) held += entry.bytes();
      while (!cache->empty() && (cache->size() >= kCachedSolutions || held > kCachedBytes)) {
        held -= cache->front().bytes();
        cache->erase(cache->begin());
      }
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
  double build_s = 0.0;                           // constructing the joint QP
  std::optional<ContinuousGuarantee> continuous;  // with continuous families
};

// The statistics, the continuous guarantee and the status of a vehicle's inequality QP
// solved with refinement (solve_refined); `joint` is its last QP. False, with out's status and
// message, when it gives no trajectory.
bool accept_refined(const Vehicle& vehicle, const PlanOptions& options, const RefinedSolve& refined,
                    const JointPositionQp& joint, JointSolution& out, Eigen::VectorXd& primal) {
  SolveStatistics& statistics = out.statistics;
  const solvers::QpResult& result = refined.result;
  const bool use_ipopt = options.backend == QpBackend::kIpopt;
  out.build_s += refined.build_s;
  statistics.qp_iterations += static_cast<int>(refined.iterations);
  statistics.qp_solver = use_ipopt ? QpSolverKind::kIpopt : QpSolverKind::kActiveSet;
  statistics.variables += 3 * joint.block();
  statistics.constraints += static_cast<int>(joint.qp().equality_values.size());
  statistics.inequalities += static_cast<int>(joint.qp().inequality_values.size());
  statistics.active_constraints += static_cast<int>(result.active_set.size());
  statistics.kkt_residual =
      std::max({statistics.kkt_residual, result.stationarity_residual, result.primal_residual});
  if (!joint.interval_rows().empty()) {
    ContinuousGuarantee& continuous = out.continuous.emplace();
    continuous.rounds = refined.rounds;
    continuous.intervals = static_cast<int>(joint.interval_rows().size());
    if (result.optimal()) continuous.certified_excess = refined.all_families_excess.value_or(0.0);
  }
  if (result.status == solvers::QpStatus::kInfeasible) {
    out.message = "vehicle \"" + vehicle.id + "\": the constraints cannot all hold; ";
    out.message += result.infeasible_constraint >= 0
                       ? "the conflict was proved at " + joint.description(result.infeasible_constraint)
                       : std::string("the keyframe conditions themselves conflict");
    if (use_ipopt) out.message += " (Ipopt: local infeasibility, no single culprit)";
    if (out.continuous)
      out.message += "; with the continuous guarantee after " + std::to_string(out.continuous->rounds) +
                     " refinement(s)" + (refined.row_limited ? ", stopped at its row limit" : "") +
                     " (guarantee \"samples\" enforces only sample times)";
    out.status = PlanStatus::kInfeasible;
    return false;
  }
  if (!result.optimal()) {
    out.message = "vehicle \"" + vehicle.id + "\": " + result.brief();
    out.status = PlanStatus::kSolverFailed;
    return false;
  }
  primal = result.primal;
  return true;
}

// x, y and z of a vehicle with inequalities, as one QP (joint_position_qp.h), or with
// obstacles as our branch and bound over it (collision_avoidance.h). `solutions` holds yaw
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
  std::optional<RefinedSolve> refined;
  if (problem.obstacles.empty())
    refined = solve_refined(vehicle, index, basis, frame, options.backend, refinement_of(options));
  JointPositionQp joint =
      refined ? std::move(refined->qp)
              : timed(out.build_s, [&] { return JointPositionQp(vehicle, index, basis, frame); });
  auto map_back = [&](const Eigen::VectorXd& primal, std::vector<AxisCoefficients>& axes) {
    for (int a = 0; a < 3; ++a)
      if (!frame.map_back(*LegendreBasis::get(basis.coefficients, basis.minimize_derivative),
                          primal.segment(a * joint.block(), joint.block()), a, axes[a]))
        return a;
    return -1;
  };
  Eigen::VectorXd primal;
  if (!refined) {
    const SearchVehicle member{&vehicle, index, &joint, frame.cost_factor(0, basis.minimize_derivative)};
    CollisionIncumbent stream;
    if (options.on_incumbent)
      stream = [&, number = 0](const std::vector<Eigen::VectorXd>& candidate, double objective,
                               double bound) mutable {
        std::vector<AxisCoefficients> axes = solutions;
        if (map_back(candidate.front(), axes) >= 0) return;
        options.on_incumbent(
            {{index}, ++number, {trajectory_plan(vehicle, basis, std::move(axes))}, objective, bound});
      };
    CollisionSearchOutcome outcome = search_collisions(problem, {member}, options, stream);
    statistics.add(outcome.statistics);
    search = std::move(outcome.search);
    out.status = outcome.status;
    if (outcome.primals.empty()) {
      message = std::move(outcome.message);
      return out;
    }
    primal = std::move(outcome.primals.front());
    // The search keeps the continuous rows as built (one interval per segment): sound, not refined.
    if (const auto excess = joint.certified_excess(primal))
      out.continuous = ContinuousGuarantee{0, static_cast<int>(joint.interval_rows().size()), *excess};
  } else if (!accept_refined(vehicle, options, *refined, joint, out, primal)) {
    return out;
  }
  if (const int axis = map_back(primal, solutions); axis >= 0) {
    message = overflow_message(vehicle, axis);
    out.status = PlanStatus::kSolverFailed;
    return out;
  }
  return out;
}

}  // namespace

KeyframePlanner::KeyframePlanner(PlanOptions options) : options_(options) {}

Plan plan_keyframes(const Problem& problem, const PlanOptions& options) {
  return KeyframePlanner(options).plan(problem);
}

PlanStatus KeyframePlanner::choose_times(const Problem& problem, size_t index, const Vehicle& given,
                                         std::optional<Vehicle>& retimed,
                                         std::optional<SegmentTimeResult>& segment_times, Plan& plan) const {
  // "As fast as the vehicle allows" (fastest_durations): the times scaled to the limits. With
  // segment-time optimisation (§6.2.1, (6.6)) too: optimised at that total, scaled to the limits
  // again (the new ratios may allow a shorter total), and optimised once more at the final
  // total, so that the plan is the optimiser's at its own total. Alternating twice is a local
  // method: the total is the fastest for the ratios found, not proven the least of all ratios.
  const bool fastest = problem.time.fastest || given.allocate_times;
  if (!fastest && !problem.time.optimize) return PlanStatus::kOptimal;
  Vehicle& planned = retimed.emplace(given);
  const RefinementOptions refinement = refinement_of(options_);
  auto make_fastest = [&] {
    FastestOutcome outcome = fastest_durations(planned, index, problem.basis, options_.backend, refinement);
    if (!outcome.ok()) plan.message = outcome.message;
    planned = with_durations(planned, outcome.durations, false);
    return outcome.status;
  };
  auto optimise = [&] {
    const Vehicle timed = initial_timing(planned, problem.time);
    SegmentTimeOptions time_options = segment_time_options(problem.time);
    time_options.backend = options_.backend;
    time_options.refinement = refinement;
    // At the limits, as the fastest search does: a coarser hull restricts more, so the times
    // found stay feasible when the plan is then refined fully.
    if (fastest) time_options.refinement.rounds = std::min(refinement.rounds, kFastestRefinementRounds);
    SegmentTimeOutcome outcome = optimize_segment_times(timed, index, problem.basis, time_options);
    if (!outcome.ok()) {
      plan.message = outcome.message;
      return outcome.status;
    }
    planned = with_durations(timed, outcome.result.durations, problem.time.time_penalty == 0.0);
    segment_times = std::move(outcome.result);
    return PlanStatus::kOptimal;
  };
  PlanStatus status = fastest ? make_fastest() : PlanStatus::kOptimal;
  if (status == PlanStatus::kOptimal && problem.time.optimize) status = optimise();
  if (status == PlanStatus::kOptimal && problem.time.optimize && fastest) status = make_fastest();
  if (status == PlanStatus::kOptimal && problem.time.optimize && fastest) status = optimise();
  return status;
}

PlanStatus KeyframePlanner::plan_vehicle(const Problem& problem, size_t index, const Vehicle& given,
                                         VehiclePlan& vehicle_plan, std::optional<Vehicle>& retimed,
                                         Plan& plan) {
  // With segment-time optimisation (§6.2.1, (6.6)) the vehicle is planned at its optimised times.
  std::optional<SegmentTimeResult> segment_times;
  retimed.reset();
  if (const PlanStatus status = choose_times(problem, index, given, retimed, segment_times, plan);
      status != PlanStatus::kOptimal)
    return status;
  const Vehicle& vehicle = retimed ? *retimed : given;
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
    DirectMinSnapSolver& solver =
        group.front() == static_cast<int>(Axis::kYaw) ? yaw_solver_ : position_solver_;
    if (!solve_axis_group(vehicle, group, problem.basis, frame, solver,
                          options_.reuse_solutions ? &cache_ : nullptr, solutions, plan.statistics,
                          plan.phases.build_s, plan.message))
      return PlanStatus::kSolverFailed;
  }
  std::optional<ObstacleSearch> search;
  std::optional<ContinuousGuarantee> continuous;
  PlanStatus status = PlanStatus::kOptimal;
  if (joint) {
    JointSolution solved = solve_position_jointly(problem, vehicle, index, frame, options_, solutions);
    plan.statistics.add(solved.statistics);
    plan.phases.build_s += solved.build_s;
    continuous = std::move(solved.continuous);
    if (!solved.message.empty()) plan.message = std::move(solved.message);
    search = std::move(solved.search);
    status = solved.status;
    if (status != PlanStatus::kOptimal && status != PlanStatus::kFeasible && status != PlanStatus::kTimeout)
      return status;
    if (options_.interrupted && options_.interrupted()) return PlanStatus::kSolverFailed;  // plan() says why
  }
  vehicle_plan = trajectory_plan(vehicle, problem.basis, std::move(solutions));
  vehicle_plan.segment_times = std::move(segment_times);
  vehicle_plan.obstacle_search = std::move(search);
  vehicle_plan.continuous = std::move(continuous);
  check_vehicle(problem, index, vehicle, vehicle_plan, plan.phases);
  return status;
}

void KeyframePlanner::check_vehicle(const Problem& problem, size_t index, const Vehicle& vehicle,
                                    VehiclePlan& vehicle_plan, PhaseTimes& phases) const {
  {
    PhaseTimer timer(phases.clearance_s);
    if (vehicle.has_inequalities()) {
      vehicle_plan.constraint_violation =
          dense_violation(point_constraints(vehicle, index), vehicle_plan, options_.check_points_per_segment);
      vehicle_plan.constraint_violation.motion_limit =
          motion_limit_excess(vehicle, vehicle_plan, options_.check_points_per_segment);
    }
    if (!problem.obstacles.empty()) vehicle_plan.clearance = check_clearance(problem, vehicle, vehicle_plan);
  }
  if (options_.feasibility || options_.require_feasible) {
    PhaseTimer timer(phases.feasibility_s);
    vehicle_plan.feasibility = analyze_feasibility(vehicle_plan, vehicle_model(vehicle));
  }
}

namespace {

bool has_trajectory(PlanStatus status) {
  return status == PlanStatus::kOptimal || status == PlanStatus::kFeasible || status == PlanStatus::kTimeout;
}

// The worse of two search outcomes that both have plans: a timeout, a limit, the optimum.
PlanStatus worse(PlanStatus a, PlanStatus b) {
  if (a == PlanStatus::kTimeout || b == PlanStatus::kTimeout) return PlanStatus::kTimeout;
  if (a == PlanStatus::kFeasible || b == PlanStatus::kFeasible) return PlanStatus::kFeasible;
  return PlanStatus::kOptimal;
}

// Whether the vehicles' own plans break some pair's rule at an enforced time (team.h): then
// they are not the team's optimum and the team is planned together.
bool pairs_conflict(const Problem& problem, const std::vector<const Vehicle*>& planned,
                    const std::vector<VehiclePlan>& plans) {
  for (size_t a = 0; a < plans.size(); ++a)
    for (size_t b = a + 1; b < plans.size(); ++b) {
      const Separation rule = separation(problem, a, b);
      for (const EnforcedTime& e :
           separation_times(*planned[a], *planned[b], problem.collision.steps_per_segment,
                            problem.collision.refine_points))
        if (separation_slack(rule, plans[a].position(e.time) - plans[b].position(e.time)) < -1e-9)
          return true;
    }
  return false;
}

// x, y and z of a vehicle from its joint QP's variables (yaw kept); false on overflow.
bool replace_position(const Basis& basis, const NondimensionalFrame& frame, int block,
                      const Eigen::VectorXd& primal, VehiclePlan& plan) {
  const auto legendre = LegendreBasis::get(basis.coefficients, basis.minimize_derivative);
  std::vector<double> knots = plan.axes.front().knots();
  plan.cost = 0.0;
  for (int a = 0; a < 3; ++a) {
    AxisCoefficients coefficients;
    if (!frame.map_back(*legendre, primal.segment(a * block, block), a, coefficients)) return false;
    plan.axes[a] = PiecewisePolynomial(legendre, knots, std::move(coefficients));
    plan.cost += plan.axes[a].cost();
  }
  return true;
}

}  // namespace

PlanStatus KeyframePlanner::plan_team(const Problem& problem, const PlannedVehicles& planned, Plan& plan) {
  TeamReport& team = plan.team.emplace();
  if (!pairs_conflict(problem, planned, plan.vehicles)) return PlanStatus::kOptimal;
  team.joint = true;
  const size_t count = planned.size();
  std::vector<NondimensionalFrame> frames;
  std::vector<JointPositionQp> joints;
  frames.reserve(count);
  joints.reserve(count);
  std::vector<SearchVehicle> members;
  {
    PhaseTimer build_timer(plan.phases.build_s);
    for (size_t q = 0; q < count; ++q) {
      frames.emplace_back(planned[q]->keyframes);
      frames.back().share_position_scale();
      joints.emplace_back(*planned[q], q, problem.basis, frames.back());
      members.push_back(
          {planned[q], q, &joints.back(), frames.back().cost_factor(0, problem.basis.minimize_derivative)});
    }
  }
  std::vector<size_t> indices(count);
  for (size_t q = 0; q < count; ++q) indices[q] = q;
  CollisionIncumbent stream;
  if (options_.on_incumbent)
    stream = [&, number = 0](const std::vector<Eigen::VectorXd>& candidate, double objective,
                             double bound) mutable {
      IncumbentPlan incumbent{indices, ++number, {}, objective, bound};
      for (size_t q = 0; q < count; ++q) {
        VehiclePlan trajectory = plan.vehicles[q];
        if (!replace_position(problem.basis, frames[q], joints[q].block(), candidate[q], trajectory)) return;
        trajectory.constraint_violation = {};
        trajectory.feasibility.reset();
        trajectory.safety.reset();
        trajectory.obstacle_search.reset();
        trajectory.clearance.reset();
        incumbent.plans.push_back(std::move(trajectory));
      }
      options_.on_incumbent(incumbent);
    };
  CollisionSearchOutcome outcome = search_collisions(problem, members, options_, stream);
  plan.statistics.add(outcome.statistics);
  team.search = outcome.search;
  team.n_b_obstacles = outcome.n_b_obstacles;
  team.n_b_vehicles = outcome.n_b_vehicles;
  team.pair_steps = outcome.pair_steps;
  team.refined_steps = outcome.refined_steps;
  if (outcome.primals.empty()) {
    plan.message = std::move(outcome.message);
    return outcome.status;
  }
  for (size_t q = 0; q < count; ++q) {
    VehiclePlan& vehicle_plan = plan.vehicles[q];
    if (!replace_position(problem.basis, frames[q], joints[q].block(), outcome.primals[q], vehicle_plan)) {
      plan.message = overflow_message(*planned[q], 0);
      return PlanStatus::kSolverFailed;
    }
    vehicle_plan.obstacle_search.reset();  // the team's search replaced this vehicle's own
    check_vehicle(problem, q, *planned[q], vehicle_plan, plan.phases);
    if (planned[q]->safety.any())
      vehicle_plan.safety = SafetyReport{check_safety(vehicle_plan, planned[q]->safety), std::nullopt, false};
  }
  return outcome.status;
}

namespace {

std::string collision_reason(const Problem& problem, const Vehicle& vehicle, const ClearanceReport& c) {
  std::ostringstream reason;
  reason << "vehicle \"" << vehicle.id << "\" ";
  if (c.clearance > 0.0)  // no sample collides: neither certified bound excludes a touch
    reason << "may touch obstacle \"" << c.collision_obstacle << "\" near t = " << c.collision_time
           << " s (sampled clearance " << c.clearance << " m; certified bounds " << c.lower_bound
           << " m from " << c.samples << " samples, " << c.certified << " m from the control points)";
  else
    reason << "collides with obstacle \"" << c.collision_obstacle << "\" at t = " << c.collision_time << " s";
  reason << " between the collision time steps: use more collision.steps_per_segment or a larger "
            "collision.margin";
  if (problem.collision.guarantee == Guarantee::kSamples)
    reason << ", or collision.guarantee \"continuous\" (the whole path kept out)";
  return reason.str();
}

std::string separation_reason(const PairSeparation& pair) {
  std::ostringstream reason;
  if (pair.distance_bound <= 0.0)
    reason << "vehicles \"" << pair.a << "\" and \"" << pair.b
           << "\" may touch near t = " << pair.distance_time << " s (distance " << pair.distance
           << " m, certified bound " << pair.distance_bound << " m)";
  else
    reason << "vehicles \"" << pair.a << "\" and \"" << pair.b << "\" break their separation rule by "
           << -pair.slack << " m at t = " << pair.slack_time << " s, more than collision.margin";
  reason << ": use more collision.steps_per_segment or collision.refine_points";
  return reason.str();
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
  const bool joint_team = plan.team && plan.team->joint;
  const std::string searcher = joint_team ? "the team search" : "the obstacle search";
  if (searched != PlanStatus::kOptimal) {
    plan.message = searched == PlanStatus::kTimeout
                       ? searcher + " ran out of time: the best plan found, with its gap"
                       : searcher + " stopped at its node limit: the best plan found, with its gap";
    return;
  }
  plan.message = joint_team ? "team optimum: every pair separated at its enforced times (branch and bound, "
                              "within its gap)"
                 : !problem.obstacles.empty()
                     ? "optimum around the obstacles (branch and bound, within its gap)"
                 : plan.statistics.inequalities > 0 ? "unique optimum of the inequality-constrained problem"
                                                    : "unique optimum of the equality-constrained problem";
  if (plan.team && !joint_team) plan.message += "; planned on their own, the vehicles keep every separation";
  if (plan.statistics.reused_solutions > 0)
    plan.message += "; " + std::to_string(plan.statistics.reused_solutions) +
                    " axis solution(s) mapped from an earlier nondimensional solve (spatial scaling, §6.2.2)";
}

// PlanOptions::require_feasible: the first vehicle whose verdict is not feasible makes the
// plan unflyable; the message names its worst peak of that verdict.
void require_flyable(bool fitted, Plan& plan) {
  for (const VehiclePlan& vehicle : plan.vehicles) {
    if (!vehicle.feasibility || vehicle.feasibility->verdict == Verdict::kFeasible) continue;
    const FeasibilityReport& report = *vehicle.feasibility;
    const Peak* named = nullptr;
    for (const Peak& peak : report.peaks)
      if (peak.verdict == report.verdict && peak.limit &&
          (!named || peak.excess() / std::max(std::abs(*peak.limit), 1e-12) >
                         named->excess() / std::max(std::abs(*named->limit), 1e-12)))
        named = &peak;
    std::ostringstream message;
    message << "vehicle \"" << vehicle.id << "\" cannot be shown to fly this plan: its feasibility is "
            << to_string(report.verdict);
    if (named)
      message << " (" << named->quantity << " " << named->value << " " << named->unit
              << (named->minimum ? " below" : " past") << " its limit " << *named->limit
              << " at t = " << named->time << " s)";
    message << (fitted ? "; slowing by at most 64 times did not fit it"
                       : "; --fit-limits slows a plan to its limits");
    plan.status = PlanStatus::kUnflyable;
    plan.message = message.str();
    return;
  }
}

}  // namespace

bool KeyframePlanner::apply_safety_check(const Problem& problem, size_t index, const Vehicle& vehicle,
                                         VehiclePlan& vehicle_plan, std::optional<Vehicle>& retimed,
                                         Plan& plan) {
  // §6.3.3: an unsafe plan is tried again with the final velocity free (a lower cost,
  // possibly safe); if that is unsafe too the vehicle keeps its current plan.
  SafetyReport safety{check_safety(vehicle_plan, vehicle.safety), std::nullopt, false};
  const Vehicle relaxed = with_final_velocity_free(vehicle);
  if (!safety.planned.safe() && relaxed.keyframes.back().fixed != vehicle.keyframes.back().fixed) {
    VehiclePlan fallback;
    std::optional<Vehicle> fallback_retimed;
    if (has_trajectory(plan_vehicle(problem, index, relaxed, fallback, fallback_retimed, plan))) {
      safety.fallback = check_safety(fallback, vehicle.safety);
      if (safety.fallback->safe()) {
        vehicle_plan = std::move(fallback);
        retimed = fallback_retimed ? std::move(fallback_retimed) : relaxed;
        safety.fallback_used = true;
      }
    }
  }
  const bool unsafe = !(safety.fallback_used || safety.planned.safe());
  vehicle_plan.safety = std::move(safety);
  return unsafe;
}

std::string KeyframePlanner::fit_limits(const Problem& problem, const PlannedVehicles& planned, Plan& plan) {
  std::vector<char> checked;
  std::vector<VehicleModel> models;
  for (size_t q = 0; q < planned.size(); ++q) {
    checked.push_back(plan.vehicles[q].clearance.has_value());
    models.push_back(vehicle_model(*planned[q]));
  }
  {
    PhaseTimer timer(plan.phases.feasibility_s);
    std::vector<VehicleModel> tightened;
    for (const VehicleModel& model : models) tightened.push_back(with_margin(model, options_.limit_margin));
    if (plan.team) {
      fit_team_to_limits(plan.vehicles, tightened);
    } else {
      for (size_t q = 0; q < planned.size(); ++q) fit_to_limits(plan.vehicles[q], tightened[q]);
    }
    // The reports against the real limits, with the scale that fitting chose and needs.
    if (options_.limit_margin < 1.0)
      for (size_t q = 0; q < planned.size(); ++q) {
        FeasibilityReport& fitted = *plan.vehicles[q].feasibility;
        FeasibilityReport real = analyze_feasibility(plan.vehicles[q], models[q]);
        real.applied_time_scale = fitted.applied_time_scale;
        real.minimum_time_scale = fitted.minimum_time_scale;
        fitted = std::move(real);
      }
  }
  PhaseTimer timer(plan.phases.clearance_s);
  std::string collision;
  for (size_t q = 0; q < planned.size(); ++q) {
    VehiclePlan& vehicle_plan = plan.vehicles[q];
    if (!checked[q] || vehicle_plan.clearance) continue;
    // Slowed: check again where the obstacles are then.
    vehicle_plan.clearance = check_clearance(problem, *planned[q], vehicle_plan);
    if (vehicle_plan.clearance->collision && collision.empty())
      collision = "vehicle \"" + planned[q]->id + "\" slowed to fit its limits collides with obstacle \"" +
                  vehicle_plan.clearance->collision_obstacle + "\" (moving obstacles are elsewhere then)";
  }
  return collision;
}

Plan KeyframePlanner::plan_headings(const Problem& problem) {
  // Yaws that differ by whole turns are one heading (yaw.h): plan the nearest turns, and say
  // so; "hold" keeps the heading before; yaws that look like degrees are warned about as the
  // user gave them.
  std::vector<ValidationError> warnings;
  const std::vector<YawMove> moves = planned_yaws(problem);
  for (const YawMove& move : moves)
    if (move.note) warnings.push_back(*move.note);
  for (ValidationError& warning : yaw_warnings(problem)) warnings.push_back(std::move(warning));
  // Keyframe attitudes become fixed accelerations at the planned yaws (attitude.h), once the
  // problem is known to be valid (plan_as_given says why not).
  Plan plan;
  const bool attitudes = has_attitudes(problem);
  if ((moves.empty() && !attitudes) || (attitudes && !validate(problem).empty())) {
    plan = plan_as_given(problem);
  } else {
    Problem planned = problem;
    apply(moves, planned);
    apply_attitudes(planned);
    plan = plan_as_given(planned);
  }
  plan.warnings = std::move(warnings);
  return plan;
}

Plan KeyframePlanner::plan(const Problem& problem) {
  // Intercepts (intercept.h): each time chosen, the keyframe added, then planned as any problem.
  const bool intercepts = std::any_of(problem.vehicles.begin(), problem.vehicles.end(),
                                      [](const Vehicle& vehicle) { return vehicle.intercept.has_value(); });
  if (!intercepts || !validate(problem).empty()) return plan_headings(problem);
  Problem chosen = problem;
  std::vector<std::optional<InterceptReport>> reports(problem.vehicles.size());
  for (size_t v = 0; v < problem.vehicles.size(); ++v) {
    const Vehicle& vehicle = problem.vehicles[v];
    if (!vehicle.intercept) continue;
    const InterceptChoice choice =
        choose_intercept(vehicle, v, problem.basis, options_.backend, refinement_of(options_));
    if (!choice.ok()) {
      Plan failed;
      failed.basis = problem.basis;
      failed.status = choice.status;
      failed.message = choice.message;
      return failed;
    }
    chosen.vehicles[v] = with_intercept(vehicle, choice.time, problem.basis);
    const TargetState target = predict(vehicle.intercept->target, choice.time);
    reports[v] = InterceptReport{choice.time,
                                 choice.cost,
                                 {target.position.x(), target.position.y(), target.position.z()},
                                 {target.velocity.x(), target.velocity.y(), target.velocity.z()},
                                 choice.evaluations};
  }
  Plan plan = plan_headings(chosen);
  for (size_t v = 0; v < plan.vehicles.size() && v < reports.size(); ++v)
    plan.vehicles[v].intercept = reports[v];
  return plan;
}

namespace {

// The work a problem asks for, bounded before any is done: a vehicle whose inequality QP
// would start with more rows than options.max_inequality_rows is refused, naming the field
// that gives the most (its rows are built, and the QP's cost grows faster than their number).
std::vector<ValidationError> work_limit_errors(const Problem& problem, const PlanOptions& options) {
  std::vector<ValidationError> errors;
  for (size_t index = 0; index < problem.vehicles.size(); ++index) {
    const RowCount count =
        initial_inequality_rows(problem.vehicles[index], index, problem.basis.coefficients);
    if (count.rows <= options.max_inequality_rows) continue;
    errors.push_back(
        {count.largest, "vehicle " + problem.vehicles[index].id + "'s corridors, polytopes and bounds give " +
                            std::to_string(count.rows) + " inequality rows before any refinement (" +
                            std::to_string(count.largest_rows) + " from this one), more than the " +
                            std::to_string(options.max_inequality_rows) +
                            " this planner takes: fewer samples, faces or segments"});
  }
  return errors;
}

}  // namespace

Plan KeyframePlanner::plan_as_given(const Problem& problem) {
  const auto start = std::chrono::steady_clock::now();
  Plan plan;
  plan.basis = problem.basis;
  {
    PhaseTimer timer(plan.phases.validation_s);
    plan.errors = validate(problem);
    if (plan.errors.empty()) plan.errors = work_limit_errors(problem, options_);
  }
  if (!plan.errors.empty()) {
    plan.status = PlanStatus::kInvalid;
    plan.message = std::to_string(plan.errors.size()) + " validation error(s)";
    return plan;
  }
  auto interrupted = [&] { return options_.interrupted && options_.interrupted(); };
  auto abandon = [&](PlanStatus status) {
    plan.status = status;
    if (interrupted()) plan.message = "interrupted";
    plan.vehicles.clear();
    return plan;
  };
  PlanStatus searched = PlanStatus::kOptimal;  // kFeasible or kTimeout when a search limit stopped a proof
  std::vector<std::optional<Vehicle>> retimed(problem.vehicles.size());  // optimised times, safety fallback
  PlannedVehicles planned(problem.vehicles.size());
  std::vector<char> unsafe(problem.vehicles.size(), 0);
  for (size_t index = 0; index < problem.vehicles.size(); ++index) {
    const Vehicle& vehicle = problem.vehicles[index];
    VehiclePlan vehicle_plan;
    const PlanStatus status = interrupted()
                                  ? PlanStatus::kSolverFailed
                                  : plan_vehicle(problem, index, vehicle, vehicle_plan, retimed[index], plan);
    if (interrupted()) return abandon(PlanStatus::kSolverFailed);
    if (!has_trajectory(status)) return abandon(status);
    searched = worse(searched, status);
    if (vehicle.safety.any())
      unsafe[index] = apply_safety_check(problem, index, vehicle, vehicle_plan, retimed[index], plan);
    planned[index] = retimed[index] ? &*retimed[index] : &vehicle;
    plan.vehicles.push_back(std::move(vehicle_plan));
  }
  if (plans_as_team(problem)) {
    const PlanStatus status = plan_team(problem, planned, plan);
    if (interrupted()) return abandon(PlanStatus::kSolverFailed);
    if (!has_trajectory(status)) return abandon(status);
    searched = worse(searched, status);
    if (plan.team->joint)
      for (size_t q = 0; q < planned.size(); ++q)
        unsafe[q] = plan.vehicles[q].safety && !plan.vehicles[q].safety->planned.safe();
  }
  std::string collision;  // the first vehicle whose shape hits an obstacle, or pair too close
  for (size_t index = 0; index < plan.vehicles.size(); ++index) {
    VehiclePlan& vehicle_plan = plan.vehicles[index];
    if (vehicle_plan.clearance && vehicle_plan.clearance->collision && collision.empty())
      collision = collision_reason(problem, *planned[index], *vehicle_plan.clearance);
  }
  if (options_.fit_limits)
    if (std::string slowed = fit_limits(problem, planned, plan); !slowed.empty() && collision.empty())
      collision = std::move(slowed);
  for (const VehiclePlan& vehicle_plan : plan.vehicles) {
    plan.cost += vehicle_plan.cost;
    plan.yaw_cost += vehicle_plan.yaw_cost;
  }
  if (plan.team) {
    PhaseTimer timer(plan.phases.clearance_s);
    plan.team->pairs = check_separations(problem, plan.vehicles);
    for (size_t q = 0; q < plan.vehicles.size(); ++q)
      plan.team->weighted_cost += problem.vehicles[q].weight * plan.vehicles[q].cost;
    for (const PairSeparation& pair : plan.team->pairs)
      if (pair.collision && collision.empty()) collision = separation_reason(pair);
  }
  plan.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  plan.phases.solve_s = plan.solve_time_s - plan.phases.validation_s - plan.phases.build_s -
                        plan.phases.feasibility_s - plan.phases.clearance_s;
  conclude(problem, collision, std::count(unsafe.begin(), unsafe.end(), 1) > 0, searched, plan);
  if (options_.require_feasible && plan.ok()) require_flyable(options_.fit_limits, plan);
  return plan;
}

}  // namespace snapplan::planner
