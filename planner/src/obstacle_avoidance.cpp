#include "obstacle_avoidance.h"

#include "snapplan/geometry/clearance.h"
#include "snapplan/planner/feasibility.h"
#include "snapplan/planner/vehicle_model.h"
#include "snapplan/solvers/branch_and_bound.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace snapplan::planner {

namespace {

// A time at which every obstacle is imposed, on its segment.
struct Step {
  int segment;
  double time;
};

std::vector<Step> collision_steps(const Vehicle& vehicle, int steps_per_segment) {
  std::vector<Step> steps;
  const auto& keyframes = vehicle.keyframes;
  for (size_t w = 0; w + 1 < keyframes.size(); ++w) {
    const double t0 = keyframes[w].time, t1 = keyframes[w + 1].time;
    for (int k = 0; k <= steps_per_segment; ++k)
      steps.push_back({static_cast<int>(w), t0 + (t1 - t0) * k / (steps_per_segment + 1)});
  }
  steps.push_back({static_cast<int>(keyframes.size()) - 2, keyframes.back().time});
  return steps;
}

}  // namespace

PlanStatus solve_around_obstacles(const Problem& problem, const Vehicle& vehicle, const JointPositionQp& joint,
                                  const PlanOptions& plan_options, const ObstacleIncumbent& on_incumbent,
                                  Eigen::VectorXd& primal, SolveStatistics& statistics, std::string& message,
                                  ObstacleSearch& search) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const CollisionOptions& options = problem.collision;
  const VehicleModel model = vehicle_model(vehicle);
  const Eigen::Vector3d size(model.collision_box.data());
  const int variables = 3 * joint.block();
  const int segments = static_cast<int>(vehicle.keyframes.size()) - 1;
  search.n_c = variables;
  search.n_b = segments * options.steps_per_segment;
  for (const Obstacle& obstacle : problem.obstacles) {
    search.n_b *= obstacle.shape.faces();
    search.face_binaries += static_cast<long>(segments) * options.steps_per_segment * obstacle.shape.faces();
  }
  if (variables > kDenseVariableLimit) {
    message = "vehicle \"" + vehicle.id + "\": " + std::to_string(variables) +
              " variables are more than the branch and bound's dense QP takes (" + std::to_string(kDenseVariableLimit) +
              "): use fewer segments or coefficients";
    search.status = "not_run";
    return PlanStatus::kSolverFailed;
  }

  solvers::DenseQp convex = joint.qp().dense();  // keyframes, inequalities, overlap rows
  const std::vector<Step> steps = collision_steps(vehicle, options.steps_per_segment);
  // Time-step overlap (7.6): |r_a(t_k) − r_a(t_{k+1})| ≤ l_a between consecutive steps.
  if (options.overlap) {
    std::vector<Eigen::RowVectorXd> rows;
    std::vector<double> values;
    for (size_t s = 0; s + 1 < steps.size(); ++s) {
      const int w = steps[s].segment;
      for (int a = 0; a < 3; ++a) {
        std::array<double, 3> unit{};
        unit[a] = 1.0;
        const Eigen::RowVectorXd difference = joint.point_row(w, steps[s].time, 0, unit, 0.0).dense(variables) -
                                              joint.point_row(w, steps[s + 1].time, 0, unit, 0.0).dense(variables);
        rows.push_back(difference);
        rows.push_back(-difference);
        values.push_back(size[a]);
        values.push_back(size[a]);
      }
    }
    const Eigen::Index base = convex.inequality_matrix.rows();
    convex.inequality_matrix.conservativeResize(base + static_cast<Eigen::Index>(rows.size()), Eigen::NoChange);
    convex.inequality_values.conservativeResize(base + static_cast<Eigen::Index>(rows.size()));
    for (size_t r = 0; r < rows.size(); ++r) {
      convex.inequality_matrix.row(base + static_cast<Eigen::Index>(r)) = rows[r];
      convex.inequality_values[base + static_cast<Eigen::Index>(r)] = values[r];
    }
  }
  // One disjunction per (obstacle, step): outside some face of the inflated obstacle. Only
  // the pairs the search uses get their rows (a 300-obstacle scene at 150 steps has 45 600
  // pairs: 100 MB of dense rows, most never used). Whether a trajectory violates a pair needs
  // only its position at the step, r(t_k) = P_k x + shift_k: point_row is linear in its
  // weights, and a face's row is its outward normal times those of P_k.
  struct Pair {
    size_t obstacle, step, offsets;  // offsets: where the inflated offsets start in pair_offsets
  };
  std::vector<Pair> pairs;
  std::vector<double> pair_offsets;
  for (size_t o = 0; o < problem.obstacles.size(); ++o)
    for (size_t k = 0; k < steps.size(); ++k) {
      const geometry::ConvexPolytope inflated = problem.obstacles[o].at(steps[k].time).inflated(size, options.margin);
      pairs.push_back({o, k, pair_offsets.size()});
      pair_offsets.insert(pair_offsets.end(), inflated.offsets.data(), inflated.offsets.data() + inflated.faces());
    }
  Eigen::MatrixXd position_rows(3 * static_cast<Eigen::Index>(steps.size()), variables);
  Eigen::VectorXd position_shifts(position_rows.rows());
  for (size_t k = 0; k < steps.size(); ++k)
    for (int a = 0; a < 3; ++a) {
      std::array<double, 3> unit{};
      unit[a] = 1.0;
      const JointPositionQp::Row row = joint.point_row(steps[k].segment, steps[k].time, 0, unit, 0.0);
      position_rows.row(3 * static_cast<Eigen::Index>(k) + a) = row.dense(variables);
      position_shifts[3 * static_cast<Eigen::Index>(k) + a] = -row.bound;
    }
  auto positions = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return position_rows * x + position_shifts; };
  // Inside every face (by more than 1e-9): a collision at the step.
  auto violated = [&](const Eigen::VectorXd& at_steps, const Pair& pair) {
    const Eigen::MatrixXd& normals = problem.obstacles[pair.obstacle].shape.normals;
    const Eigen::Vector3d p = at_steps.segment<3>(3 * static_cast<Eigen::Index>(pair.step));
    for (Eigen::Index f = 0; f < normals.rows(); ++f)
      if (normals.row(f).dot(p) - pair_offsets[pair.offsets + f] >= -1e-9) return false;
    return true;
  };
  auto disjunction = [&](const Pair& pair) {
    const Eigen::MatrixXd& normals = problem.obstacles[pair.obstacle].shape.normals;
    const Step& step = steps[pair.step];
    solvers::Disjunction d;
    d.rows.resize(normals.rows(), variables);
    d.values.resize(normals.rows());
    for (Eigen::Index f = 0; f < normals.rows(); ++f) {
      const std::array<double, 3> outward{-normals(f, 0), -normals(f, 1), -normals(f, 2)};
      const JointPositionQp::Row row =
          joint.point_row(step.segment, step.time, 0, outward, -pair_offsets[pair.offsets + f]);
      d.rows.row(f) = row.dense(variables);
      d.values[f] = row.bound;
    }
    return d;
  };
  search.disjunctions = static_cast<int>(pairs.size());

  // The lazy loop: the pairs some optimum violates, until an optimum violates none.
  solvers::DisjunctiveQp relaxed;
  relaxed.qp = convex;
  std::vector<char> used(pairs.size(), 0);
  solvers::DualActiveSetQp root_solver;
  const solvers::QpResult root = root_solver.solve(convex);
  statistics.qp_iterations += root.iterations;
  if (!root.optimal()) {
    search.status = root.status == solvers::QpStatus::kInfeasible ? "infeasible" : "numerical_failure";
    message = "vehicle \"" + vehicle.id + "\": infeasible before any obstacle is imposed: the keyframes, constraints" +
              (options.overlap ? " and time-step overlap (7.6: consecutive steps within the vehicle's box size — more "
                                 "collision.steps_per_segment for long segments)"
                               : "") +
              " cannot all hold (" + root.brief() + ")";
    return root.status == solvers::QpStatus::kInfeasible ? PlanStatus::kInfeasible : PlanStatus::kSolverFailed;
  }
  // The pairs the obstacle-free optimum violates (every pair when not lazy); the search adds
  // each further pair a node solution violates (BranchAndBoundOptions::separate).
  auto violated_pairs = [&](const Eigen::VectorXd& x) {
    std::vector<solvers::Disjunction> more;
    const Eigen::VectorXd at_steps = positions(x);
    for (size_t k = 0; k < pairs.size(); ++k)
      if (!used[k] && (!plan_options.lazy_obstacle_pairs || violated(at_steps, pairs[k]))) {
        used[k] = 1;
        more.push_back(disjunction(pairs[k]));
      }
    return more;
  };
  relaxed.disjunctions = violated_pairs(root.primal);
  solvers::BranchAndBoundResult result;
  if (relaxed.disjunctions.empty()) {  // the obstacle-free optimum avoids every obstacle already
    result.status = solvers::SearchStatus::kOptimal;
    result.primal = root.primal;
    result.objective = result.bound = root.objective;
    result.gap = 0.0;
  } else {
    if (plan_options.search_log)
      *plan_options.search_log << "vehicle \"" << vehicle.id << "\": " << relaxed.disjunctions.size() << " of "
                               << pairs.size() << " (obstacle, step) disjunctions to start; costs below in "
                               << "nondimensional units\n";
    auto separate = [&](const Eigen::VectorXd& x) {
      std::vector<solvers::Disjunction> more = violated_pairs(x);
      if (plan_options.search_log && !more.empty())
        *plan_options.search_log << "  + " << more.size() << " (obstacle, step) disjunction(s) a node violated\n";
      return more;
    };
    // Every incumbent avoids every pair: separation leaves none violated.
    auto offer = [&](const solvers::Incumbent& incumbent) {
      if (on_incumbent) on_incumbent(incumbent.primal, incumbent.objective, incumbent.bound);
    };
    result = solvers::BranchAndBound({.time_limit_s = std::max(options.time_limit_s - elapsed(), 0.0),
                                      .node_limit = options.node_limit,
                                      .relative_gap = options.relative_gap,
                                      .branching = plan_options.branching,
                                      .warm_start = plan_options.warm_start_nodes,
                                      .on_incumbent = offer,
                                      .interrupted = plan_options.interrupted,
                                      .separate = plan_options.lazy_obstacle_pairs
                                                      ? std::function<std::vector<solvers::Disjunction>(
                                                            const Eigen::VectorXd&)>(separate)
                                                      : nullptr,
                                      .log = plan_options.search_log,
                                      .log_interval_s = plan_options.search_log_interval_s})
                 .solve(relaxed);
    search.rounds = 1 + result.separations;
    search.nodes = result.nodes;
    search.qp_iterations = result.qp_iterations;
    search.incumbents = result.incumbents;
  }
  const double time_before_search = elapsed() - result.time_s;
  search.disjunctions_used = static_cast<int>(std::count(used.begin(), used.end(), 1));
  search.status = std::string(solvers::to_string(result.status));
  search.time_s = elapsed();
  search.time_to_first_s = result.time_to_first_s >= 0 ? time_before_search + result.time_to_first_s : search.time_s;
  search.time_to_optimal_s =
      result.time_to_optimal_s >= 0 ? time_before_search + result.time_to_optimal_s : search.time_s;
  search.cost = result.objective;  // nondimensional here; the caller converts
  search.bound = result.bound;
  search.gap = result.gap;
  statistics.qp_solver = "branch_and_bound";
  statistics.variables += variables;
  statistics.constraints += static_cast<int>(convex.equality_values.size());
  statistics.inequalities += static_cast<int>(convex.inequality_values.size());
  statistics.qp_iterations += static_cast<int>(search.qp_iterations);
  switch (result.status) {
    case solvers::SearchStatus::kOptimal:
    case solvers::SearchStatus::kFeasible:
      primal = result.primal;
      if (result.status == solvers::SearchStatus::kOptimal) return PlanStatus::kOptimal;
      return search.time_s >= options.time_limit_s ? PlanStatus::kTimeout : PlanStatus::kFeasible;
    case solvers::SearchStatus::kInfeasible:
      message = "vehicle \"" + vehicle.id + "\": no trajectory keeps out of the obstacles at the " +
                std::to_string(options.steps_per_segment) +
                " time steps per segment with these keyframes (and the time-step overlap)";
      return PlanStatus::kInfeasible;
    default:
      message = "vehicle \"" + vehicle.id + "\": the obstacle search found no plan that avoids every obstacle within " +
                "its limits (" + result.message + ")";
      return PlanStatus::kSolverFailed;
  }
}

ClearanceReport check_clearance(const Problem& problem, const Vehicle& vehicle, const VehiclePlan& plan) {
  const CollisionOptions& options = problem.collision;
  const Eigen::Vector3d size(vehicle_model(vehicle).collision_box.data());
  std::vector<geometry::ConvexPolytope> shapes;
  double obstacle_speed = 0.0;  // the fastest any obstacle moves
  for (const Obstacle& obstacle : problem.obstacles) {
    shapes.push_back(obstacle.shape);
    obstacle_speed = std::max(obstacle_speed, Eigen::Vector3d(obstacle.velocity.data()).norm());
    for (size_t i = 1; i < obstacle.path.size(); ++i) {
      const Eigen::Vector3d step = Eigen::Vector3d(obstacle.path[i].second.data()) - Eigen::Vector3d(obstacle.path[i - 1].second.data());
      obstacle_speed = std::max(obstacle_speed, step.norm() / (obstacle.path[i].first - obstacle.path[i - 1].first));
    }
  }
  const geometry::ClearanceQuery query(options.cylinder ? geometry::VehicleShape::kCylinder : geometry::VehicleShape::kBox,
                                       size, shapes);
  // ‖ṙ‖ ≤ ‖(max|ẋ|, max|ẏ|, max|ż|)‖ with certified per-axis peaks.
  double speed = 0.0;
  for (int a = 0; a < 3; ++a) speed += std::pow(certified_axis_peak(plan, static_cast<Axis>(a), 1), 2);
  const double relative_speed = std::sqrt(speed) + obstacle_speed;
  const double duration = plan.end_time() - plan.start_time();
  constexpr int kMaxSamples = 200000;
  const int intervals = std::clamp(static_cast<int>(std::ceil(duration * relative_speed / (2.0 * options.check_resolution))),
                                   1, kMaxSamples);
  ClearanceReport report;
  report.shape = options.cylinder ? "cylinder" : "box";
  report.spacing = duration / intervals;
  report.clearance = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= intervals; ++i) {
    const double t = i == intervals ? plan.end_time() : plan.start_time() + i * report.spacing;
    const Eigen::Vector3d p(plan.axis(Axis::kX).evaluate(t), plan.axis(Axis::kY).evaluate(t), plan.axis(Axis::kZ).evaluate(t));
    ++report.samples;
    for (int o = 0; o < query.obstacles(); ++o) {
      const Eigen::Vector3d offset(problem.obstacles[o].offset(t).data());
      // Bounding boxes farther apart than the closest obstacle so far: neither a collision
      // nor a new minimum, no FCL query needed.
      if (const double far = query.bounding_distance(o, p, offset); far > 0.0 && far >= report.clearance) continue;
      const geometry::ClearanceQuery::Answer answer = query.query(o, p, offset);
      if (answer.collides && !report.collision) {
        report.collision = true;
        report.collision_time = t;
        report.collision_obstacle = problem.obstacles[o].id;
      }
      if (answer.distance < report.clearance) {
        report.clearance = answer.distance;
        report.time = t;
        report.obstacle = problem.obstacles[o].id;
      }
    }
  }
  report.lower_bound = report.clearance - relative_speed * report.spacing / 2.0;
  return report;
}

}  // namespace snapplan::planner
