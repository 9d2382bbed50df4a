#include "obstacle_avoidance.h"

#include "snapplan/planner/model/vehicle_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace snapplan::planner {

namespace {

std::array<double, 3> unit_vector(int axis) {
  std::array<double, 3> unit{};
  unit[axis] = 1.0;
  return unit;
}

}  // namespace

ObstacleAvoidance::ObstacleAvoidance(const Problem& problem, const Vehicle& vehicle,
                                     const JointPositionQp& joint, const PlanOptions& options)
    : problem_(problem),
      vehicle_(vehicle),
      joint_(joint),
      options_(options),
      variables_(3 * joint.block()),
      size_(vehicle_model(vehicle).collision_box.data()) {
  const int steps_per_segment = problem.collision.steps_per_segment;
  const auto& keyframes = vehicle.keyframes;
  for (size_t w = 0; w + 1 < keyframes.size(); ++w) {
    const double t0 = keyframes[w].time, t1 = keyframes[w + 1].time;
    for (int k = 0; k <= steps_per_segment; ++k)
      steps_.push_back({static_cast<int>(w), t0 + (t1 - t0) * k / (steps_per_segment + 1)});
  }
  steps_.push_back({static_cast<int>(keyframes.size()) - 2, keyframes.back().time});
}

void ObstacleAvoidance::count_variables(ObstacleSearch& search) const {
  const CollisionOptions& options = problem_.collision;
  const int segments = static_cast<int>(vehicle_.keyframes.size()) - 1;
  search.n_c = variables_;
  search.n_b = segments * options.steps_per_segment;
  for (const Obstacle& obstacle : problem_.obstacles) {
    search.n_b *= obstacle.shape.faces();
    search.face_binaries += static_cast<long>(segments) * options.steps_per_segment * obstacle.shape.faces();
  }
}

// Time-step overlap (7.6): |r_a(t_k) − r_a(t_{k+1})| ≤ l_a between consecutive steps.
void ObstacleAvoidance::add_overlap_rows() {
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> values;
  for (size_t s = 0; s + 1 < steps_.size(); ++s) {
    const int w = steps_[s].segment;
    for (int a = 0; a < 3; ++a) {
      const Eigen::RowVectorXd difference =
          joint_.point_row(w, steps_[s].time, 0, unit_vector(a), 0.0).dense(variables_) -
          joint_.point_row(w, steps_[s + 1].time, 0, unit_vector(a), 0.0).dense(variables_);
      rows.push_back(difference);
      rows.push_back(-difference);
      values.push_back(size_[a]);
      values.push_back(size_[a]);
    }
  }
  const Eigen::Index base = convex_.inequality_matrix.rows();
  convex_.inequality_matrix.conservativeResize(base + static_cast<Eigen::Index>(rows.size()),
                                               Eigen::NoChange);
  convex_.inequality_values.conservativeResize(base + static_cast<Eigen::Index>(rows.size()));
  for (size_t r = 0; r < rows.size(); ++r) {
    convex_.inequality_matrix.row(base + static_cast<Eigen::Index>(r)) = rows[r];
    convex_.inequality_values[base + static_cast<Eigen::Index>(r)] = values[r];
  }
}

// One disjunction per (obstacle, step): outside some face of the inflated obstacle. Only the
// pairs the search uses get their rows (a 300-obstacle scene at 150 steps has 45 600 pairs:
// 100 MB of dense rows, most never used); here each pair keeps only its face offsets.
void ObstacleAvoidance::build_pairs() {
  for (size_t o = 0; o < problem_.obstacles.size(); ++o)
    for (size_t k = 0; k < steps_.size(); ++k) {
      const geometry::ConvexPolytope inflated =
          problem_.obstacles[o].at(steps_[k].time).inflated(size_, problem_.collision.margin);
      pairs_.push_back({o, k, pair_offsets_.size()});
      pair_offsets_.insert(pair_offsets_.end(), inflated.offsets.data(),
                           inflated.offsets.data() + inflated.faces());
    }
  used_.assign(pairs_.size(), 0);
}

// Whether a trajectory violates a pair needs only its position at the step,
// r(t_k) = P_k x + shift_k: point_row is linear in its weights, and a face's row is its
// outward normal times those of P_k.
void ObstacleAvoidance::build_position_rows() {
  position_rows_.resize(3 * static_cast<Eigen::Index>(steps_.size()), variables_);
  position_shifts_.resize(position_rows_.rows());
  for (size_t k = 0; k < steps_.size(); ++k)
    for (int a = 0; a < 3; ++a) {
      const JointPositionQp::Row row =
          joint_.point_row(steps_[k].segment, steps_[k].time, 0, unit_vector(a), 0.0);
      position_rows_.row(3 * static_cast<Eigen::Index>(k) + a) = row.dense(variables_);
      position_shifts_[3 * static_cast<Eigen::Index>(k) + a] = -row.bound;
    }
}

// Inside every face (by more than 1e-9): a collision at the step.
bool ObstacleAvoidance::violated(const Eigen::VectorXd& at_steps, const Pair& pair) const {
  const Eigen::MatrixXd& normals = problem_.obstacles[pair.obstacle].shape.normals;
  const Eigen::Vector3d p = at_steps.segment<3>(3 * static_cast<Eigen::Index>(pair.step));
  for (Eigen::Index f = 0; f < normals.rows(); ++f)
    if (normals.row(f).dot(p) - pair_offsets_[pair.offsets + f] >= -1e-9) return false;
  return true;
}

// −n_f · r(t_k) ≤ −s_f(t_k) for each face f: the vehicle outside that face.
solvers::Disjunction ObstacleAvoidance::disjunction(const Pair& pair) const {
  const Eigen::MatrixXd& normals = problem_.obstacles[pair.obstacle].shape.normals;
  const Step& step = steps_[pair.step];
  solvers::Disjunction d;
  d.rows.resize(normals.rows(), variables_);
  d.values.resize(normals.rows());
  for (Eigen::Index f = 0; f < normals.rows(); ++f) {
    const std::array<double, 3> outward{-normals(f, 0), -normals(f, 1), -normals(f, 2)};
    const JointPositionQp::Row row =
        joint_.point_row(step.segment, step.time, 0, outward, -pair_offsets_[pair.offsets + f]);
    d.rows.row(f) = row.dense(variables_);
    d.values[f] = row.bound;
  }
  return d;
}

std::vector<solvers::Disjunction> ObstacleAvoidance::take_violated_pairs(const Eigen::VectorXd& x) {
  std::vector<solvers::Disjunction> more;
  const Eigen::VectorXd at_steps = position_rows_ * x + position_shifts_;
  for (size_t k = 0; k < pairs_.size(); ++k)
    if (!used_[k] && (!options_.lazy_obstacle_pairs || violated(at_steps, pairs_[k]))) {
      used_[k] = 1;
      more.push_back(disjunction(pairs_[k]));
    }
  return more;
}

solvers::BranchAndBoundResult ObstacleAvoidance::run_branch_and_bound(const solvers::DisjunctiveQp& relaxed,
                                                                      const ObstacleIncumbent& on_incumbent,
                                                                      double time_limit_s) {
  std::ostream* log = options_.search_log;
  if (log)
    *log << "vehicle \"" << vehicle_.id << "\": " << relaxed.disjunctions.size() << " of " << pairs_.size()
         << " (obstacle, step) disjunctions to start; costs below in nondimensional units\n";
  // The pairs a node solution violates join the search (BranchAndBoundOptions::separate).
  auto separate = [&](const Eigen::VectorXd& x) {
    std::vector<solvers::Disjunction> more = take_violated_pairs(x);
    if (log && !more.empty())
      *log << "  + " << more.size() << " (obstacle, step) disjunction(s) a node violated\n";
    return more;
  };
  // Every incumbent avoids every pair: separation leaves none violated.
  auto offer = [&](const solvers::Incumbent& incumbent) {
    if (on_incumbent) on_incumbent(incumbent.primal, incumbent.objective, incumbent.bound);
  };
  const CollisionOptions& collision = problem_.collision;
  using Separation = std::function<std::vector<solvers::Disjunction>(const Eigen::VectorXd&)>;
  return solvers::BranchAndBound({.time_limit_s = time_limit_s,
                                  .node_limit = collision.node_limit,
                                  .relative_gap = collision.relative_gap,
                                  .branching = options_.branching,
                                  .warm_start = options_.warm_start_nodes,
                                  .on_incumbent = offer,
                                  .interrupted = options_.interrupted,
                                  .separate = options_.lazy_obstacle_pairs ? Separation(separate) : nullptr,
                                  .log = log,
                                  .log_interval_s = options_.search_log_interval_s})
      .solve(relaxed);
}

std::string ObstacleAvoidance::infeasible_root_message(const solvers::QpResult& root) const {
  return "vehicle \"" + vehicle_.id +
         "\": infeasible before any obstacle is imposed: the keyframes, constraints" +
         (problem_.collision.overlap
              ? " and time-step overlap (7.6: consecutive steps within the vehicle's box size — "
                "more collision.steps_per_segment for long segments)"
              : "") +
         " cannot all hold (" + root.brief() + ")";
}

PlanStatus ObstacleAvoidance::plan_status(const solvers::BranchAndBoundResult& result,
                                          std::string& message) const {
  switch (result.status) {
    case solvers::SearchStatus::kOptimal:
      return PlanStatus::kOptimal;
    case solvers::SearchStatus::kFeasible:
      return result.stopped_by == solvers::SearchStop::kTimeLimit ? PlanStatus::kTimeout
                                                                  : PlanStatus::kFeasible;
    case solvers::SearchStatus::kInfeasible:
      message = "vehicle \"" + vehicle_.id + "\": no trajectory keeps out of the obstacles at the " +
                std::to_string(problem_.collision.steps_per_segment) +
                " time steps per segment with these keyframes (and the time-step overlap)";
      return PlanStatus::kInfeasible;
    default:
      message = "vehicle \"" + vehicle_.id +
                "\": the obstacle search found no plan that avoids every obstacle within " + "its limits (" +
                result.message + ")";
      return PlanStatus::kSolverFailed;
  }
}

ObstacleSearchOutcome ObstacleAvoidance::solve(const ObstacleIncumbent& on_incumbent) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  ObstacleSearchOutcome outcome;
  ObstacleSearch& search = outcome.search;
  count_variables(search);
  if (variables_ > kDenseVariableLimit) {
    outcome.message = "vehicle \"" + vehicle_.id + "\": " + std::to_string(variables_) +
                      " variables are more than the branch and bound's dense QP takes (" +
                      std::to_string(kDenseVariableLimit) + "): use fewer segments or coefficients";
    search.status = solvers::SearchStatus::kNotRun;
    outcome.status = PlanStatus::kSolverFailed;
    return outcome;
  }
  convex_ = joint_.qp().dense();
  if (problem_.collision.overlap) add_overlap_rows();
  build_pairs();
  build_position_rows();
  search.disjunctions = static_cast<int>(pairs_.size());

  // The obstacle-free optimum: infeasible there means infeasible with obstacles too.
  solvers::DualActiveSetQp root_solver;
  const solvers::QpResult root = root_solver.solve(convex_);
  outcome.statistics.qp_iterations += root.iterations;
  if (!root.optimal()) {
    const bool infeasible = root.status == solvers::QpStatus::kInfeasible;
    search.status =
        infeasible ? solvers::SearchStatus::kInfeasible : solvers::SearchStatus::kNumericalFailure;
    outcome.message = infeasible_root_message(root);
    outcome.status = infeasible ? PlanStatus::kInfeasible : PlanStatus::kSolverFailed;
    return outcome;
  }
  // The search starts with the pairs the obstacle-free optimum violates (every pair when
  // not lazy) and adds each further pair a node solution violates.
  solvers::DisjunctiveQp relaxed;
  relaxed.qp = convex_;
  relaxed.disjunctions = take_violated_pairs(root.primal);
  solvers::BranchAndBoundResult result;
  if (relaxed.disjunctions.empty()) {  // the obstacle-free optimum avoids every obstacle already
    result.status = solvers::SearchStatus::kOptimal;
    result.primal = root.primal;
    result.objective = result.bound = root.objective;
    result.gap = 0.0;
  } else {
    result = run_branch_and_bound(relaxed, on_incumbent,
                                  std::max(problem_.collision.time_limit_s - elapsed(), 0.0));
    search.rounds = 1 + result.separations;
    search.nodes = result.nodes;
    search.qp_iterations = result.qp_iterations;
    search.incumbents = result.incumbents;
  }
  const double time_before_search = elapsed() - result.time_s;
  search.disjunctions_used = static_cast<int>(std::count(used_.begin(), used_.end(), 1));
  search.status = result.status;
  search.time_s = elapsed();
  search.time_to_first_s =
      result.time_to_first_s >= 0 ? time_before_search + result.time_to_first_s : search.time_s;
  search.time_to_optimal_s =
      result.time_to_optimal_s >= 0 ? time_before_search + result.time_to_optimal_s : search.time_s;
  search.cost = result.objective;  // nondimensional here; the caller converts
  search.bound = result.bound;
  search.gap = result.gap;
  SolveStatistics& statistics = outcome.statistics;
  statistics.qp_solver = QpSolverKind::kBranchAndBound;
  statistics.variables = variables_;
  statistics.constraints = static_cast<int>(convex_.equality_values.size());
  statistics.inequalities = static_cast<int>(convex_.inequality_values.size());
  statistics.qp_iterations += static_cast<int>(search.qp_iterations);
  outcome.status = plan_status(result, outcome.message);
  if (result.has_solution()) outcome.primal = result.primal;
  return outcome;
}

}  // namespace snapplan::planner
