#include "collision_avoidance.h"

#include "snapplan/planner/model/vehicle_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace snapplan::planner {

namespace {

// An alternative's violation tolerance (m), as for the branch and bound's own rows.
constexpr double kTolerance = 1e-9;

// Index of the segment of `knots` that holds t (the last one at the end).
int segment_at(const std::vector<Keyframe>& keyframes, double t) {
  const auto after = std::upper_bound(keyframes.begin() + 1, keyframes.end() - 1, t,
                                      [](double time, const Keyframe& k) { return time < k.time; });
  return static_cast<int>(after - keyframes.begin()) - 1;
}

void append_rows(solvers::DenseQp& qp, const std::vector<Eigen::RowVectorXd>& rows,
                 const std::vector<double>& values) {
  const Eigen::Index base = qp.inequality_matrix.rows();
  const auto count = static_cast<Eigen::Index>(rows.size());
  qp.inequality_matrix.conservativeResize(base + count, Eigen::NoChange);
  qp.inequality_values.conservativeResize(base + count);
  for (Eigen::Index r = 0; r < count; ++r) {
    qp.inequality_matrix.row(base + r) = rows[r];
    qp.inequality_values[base + r] = values[r];
  }
}

}  // namespace

CollisionAvoidance::CollisionAvoidance(const Problem& problem, std::vector<SearchVehicle> vehicles,
                                       const PlanOptions& options)
    : problem_(problem), options_(options) {
  for (const SearchVehicle& vehicle : vehicles) add_member(vehicle);
  double largest = 0.0;
  for (const Member& m : members_) largest = std::max(largest, m.given.vehicle->weight * m.given.cost_factor);
  objective_unit_ = largest > 0.0 ? largest : 1.0;
  for (Member& m : members_) m.weight = m.given.vehicle->weight * m.given.cost_factor / objective_unit_;
  for (size_t m = 0; m < members_.size(); ++m)
    for (const Obstacle& obstacle : problem.obstacles)
      for (size_t k = 0; k < members_[m].steps.size(); ++k) {
        const geometry::ConvexPolytope inflated =
            obstacle.at(members_[m].step_times[k]).inflated(members_[m].size, problem.collision.margin);
        obstacle_pairs_.push_back(
            {m, static_cast<size_t>(&obstacle - problem.obstacles.data()), k, face_offsets_.size()});
        face_offsets_.insert(face_offsets_.end(), inflated.offsets.data(),
                             inflated.offsets.data() + inflated.faces());
      }
  for (size_t a = 0; a < members_.size(); ++a)
    for (size_t b = a + 1; b < members_.size(); ++b) add_pair_times(a, b);
  obstacle_used_.assign(obstacle_pairs_.size(), 0);
  pair_used_.assign(pair_times_.size(), 0);
}

void CollisionAvoidance::add_member(const SearchVehicle& vehicle) {
  Member m;
  m.given = vehicle;
  m.offset = variables_;
  m.variables = 3 * vehicle.joint->block();
  variables_ += m.variables;
  m.size = Eigen::Vector3d(vehicle_model(*vehicle.vehicle).collision_box.data());
  const auto& keyframes = vehicle.vehicle->keyframes;
  m.step_times = collision_steps(*vehicle.vehicle, problem_.collision.steps_per_segment);
  for (double t : m.step_times) m.steps.push_back(vehicle.joint->position_row(segment_at(keyframes, t), t));
  members_.push_back(std::move(m));
}

void CollisionAvoidance::add_pair_times(size_t a, size_t b) {
  const Member &ma = members_[a], &mb = members_[b];
  const Separation rule = separation(problem_, ma.given.index, mb.given.index);
  const auto& ka = ma.given.vehicle->keyframes;
  const auto& kb = mb.given.vehicle->keyframes;
  for (const EnforcedTime& e :
       separation_times(*ma.given.vehicle, *mb.given.vehicle, problem_.collision.steps_per_segment,
                        problem_.team.refine_points))
    pair_times_.push_back({a, b, rule, e.time, ma.given.joint->position_row(segment_at(ka, e.time), e.time),
                           mb.given.joint->position_row(segment_at(kb, e.time), e.time), e.at_step});
}

void CollisionAvoidance::count_variables(CollisionSearchOutcome& outcome) const {
  ObstacleSearch& search = outcome.search;
  search.n_c = variables_;
  const int n_k = problem_.collision.steps_per_segment;
  for (const Member& m : members_) {
    const double interior = static_cast<double>(m.given.vehicle->keyframes.size() - 1) * n_k;
    double product = interior;
    for (const Obstacle& obstacle : problem_.obstacles) {
      product *= obstacle.shape.faces();
      search.face_binaries += static_cast<long>(interior) * obstacle.shape.faces();
    }
    if (!problem_.obstacles.empty()) outcome.n_b_obstacles += product;
  }
  // (7.10)'s n_w n_k per pair: the enforced steps where not both vehicles are at a keyframe.
  auto at_keyframe = [](const Member& m, double t) {
    const auto& keyframes = m.given.vehicle->keyframes;
    return std::any_of(keyframes.begin(), keyframes.end(), [t](const Keyframe& k) { return k.time == t; });
  };
  for (const PairTime& p : pair_times_)
    if (p.at_step) {
      ++outcome.pair_steps;
      if (!(at_keyframe(members_[p.a], p.time) && at_keyframe(members_[p.b], p.time))) {
        outcome.n_b_vehicles += 6;
        search.face_binaries += 6;
      }
    }
  search.n_b = outcome.n_b_obstacles + outcome.n_b_vehicles;
}

// Each vehicle's QP in its own columns, its cost weighted (7.7); then the time-step overlap
// (7.6): |r_a(t_k) − r_a(t_{k+1})| ≤ l_a between consecutive steps of a vehicle.
void CollisionAvoidance::build_convex() {
  int equalities = 0, inequalities = 0;
  std::vector<solvers::DenseQp> parts;
  for (const Member& m : members_) {
    parts.push_back(m.given.joint->qp().dense());
    equalities += static_cast<int>(parts.back().equality_values.size());
    inequalities += static_cast<int>(parts.back().inequality_values.size());
  }
  convex_.hessian = Eigen::MatrixXd::Zero(variables_, variables_);
  convex_.linear_cost = Eigen::VectorXd::Zero(variables_);
  convex_.equality_matrix = Eigen::MatrixXd::Zero(equalities, variables_);
  convex_.equality_values.resize(equalities);
  convex_.inequality_matrix = Eigen::MatrixXd::Zero(inequalities, variables_);
  convex_.inequality_values.resize(inequalities);
  int e = 0, i = 0;
  for (size_t q = 0; q < members_.size(); ++q) {
    const Member& m = members_[q];
    const solvers::DenseQp& part = parts[q];
    const auto me = part.equality_values.size(), mi = part.inequality_values.size();
    convex_.hessian.block(m.offset, m.offset, m.variables, m.variables) = m.weight * part.hessian;
    convex_.equality_matrix.block(e, m.offset, me, m.variables) = part.equality_matrix;
    convex_.equality_values.segment(e, me) = part.equality_values;
    convex_.inequality_matrix.block(i, m.offset, mi, m.variables) = part.inequality_matrix;
    convex_.inequality_values.segment(i, mi) = part.inequality_values;
    e += static_cast<int>(me);
    i += static_cast<int>(mi);
  }
  if (!problem_.collision.overlap) return;
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> values;
  for (const Member& m : members_)
    for (size_t s = 0; s + 1 < m.steps.size(); ++s)
      for (int a = 0; a < 3; ++a) {
        Eigen::RowVectorXd difference = Eigen::RowVectorXd::Zero(variables_);
        const double constant = m.steps[s].add_to(difference, m.offset, Eigen::Vector3d::Unit(a), 1.0) +
                                m.steps[s + 1].add_to(difference, m.offset, Eigen::Vector3d::Unit(a), -1.0);
        rows.push_back(difference);
        values.push_back(m.size[a] - constant);
        rows.push_back(-difference);
        values.push_back(m.size[a] + constant);
      }
  append_rows(convex_, rows, values);
}

Eigen::VectorXd CollisionAvoidance::member_primal(const Eigen::VectorXd& x, size_t m) const {
  return x.segment(members_[m].offset, members_[m].variables);
}

// Inside every face (by more than the tolerance): a collision at the step.
bool CollisionAvoidance::violated(const Eigen::VectorXd& x, const ObstaclePair& pair) const {
  const Member& m = members_[pair.member];
  const Eigen::MatrixXd& normals = problem_.obstacles[pair.obstacle].shape.normals;
  const Eigen::Vector3d p = m.steps[pair.step].at(x.segment(m.offset, m.variables));
  for (Eigen::Index f = 0; f < normals.rows(); ++f)
    if (normals.row(f).dot(p) - face_offsets_[pair.offsets + f] >= -kTolerance) return false;
  return true;
}

double CollisionAvoidance::slack(const Eigen::VectorXd& x, const PairTime& pair) const {
  const Member &a = members_[pair.a], &b = members_[pair.b];
  return separation_slack(pair.rule, pair.row_a.at(x.segment(a.offset, a.variables)) -
                                         pair.row_b.at(x.segment(b.offset, b.variables)));
}

// −n_f · r(t_k) ≤ −s_f(t_k) for each face f: the vehicle outside that face.
solvers::Disjunction CollisionAvoidance::disjunction(const ObstaclePair& pair) const {
  const Member& m = members_[pair.member];
  const Eigen::MatrixXd& normals = problem_.obstacles[pair.obstacle].shape.normals;
  solvers::Disjunction d;
  d.rows = Eigen::MatrixXd::Zero(normals.rows(), variables_);
  d.values.resize(normals.rows());
  for (Eigen::Index f = 0; f < normals.rows(); ++f) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(variables_);
    const double constant = m.steps[pair.step].add_to(row, m.offset, -normals.row(f).transpose(), 1.0);
    d.rows.row(f) = row;
    d.values[f] = -face_offsets_[pair.offsets + f] - constant;
  }
  return d;
}

// The six half-spaces of (7.8) on p = r_a − r_b, each as −d · p ≤ −distance.
solvers::Disjunction CollisionAvoidance::disjunction(const PairTime& pair) const {
  const Member &a = members_[pair.a], &b = members_[pair.b];
  const std::array<std::pair<Eigen::Vector3d, double>, 6> sides = {{
      {Eigen::Vector3d::UnitX(), pair.rule.horizontal},
      {-Eigen::Vector3d::UnitX(), pair.rule.horizontal},
      {Eigen::Vector3d::UnitY(), pair.rule.horizontal},
      {-Eigen::Vector3d::UnitY(), pair.rule.horizontal},
      {Eigen::Vector3d::UnitZ(), pair.rule.b_below_a},
      {-Eigen::Vector3d::UnitZ(), pair.rule.a_below_b},
  }};
  solvers::Disjunction d;
  d.rows = Eigen::MatrixXd::Zero(6, variables_);
  d.values.resize(6);
  for (int s = 0; s < 6; ++s) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(variables_);
    const double constant = pair.row_a.add_to(row, a.offset, -sides[s].first, 1.0) +
                            pair.row_b.add_to(row, b.offset, -sides[s].first, -1.0);
    d.rows.row(s) = row;
    d.values[s] = -sides[s].second - constant;
  }
  return d;
}

std::vector<solvers::Disjunction> CollisionAvoidance::take_violated(const Eigen::VectorXd& x) {
  std::vector<solvers::Disjunction> more;
  const bool lazy = options_.lazy_obstacle_pairs;
  for (size_t k = 0; k < obstacle_pairs_.size(); ++k)
    if (!obstacle_used_[k] && (!lazy || violated(x, obstacle_pairs_[k]))) {
      obstacle_used_[k] = 1;
      more.push_back(disjunction(obstacle_pairs_[k]));
    }
  for (size_t k = 0; k < pair_times_.size(); ++k)
    if (pair_times_[k].at_step && !pair_used_[k] && (!lazy || slack(x, pair_times_[k]) < -kTolerance)) {
      pair_used_[k] = 1;
      more.push_back(disjunction(pair_times_[k]));
    }
  if (!more.empty()) return more;
  // Every step kept: the worst violated refinement time of each interval (a run of
  // refinement times between two steps) joins.
  const size_t count = pair_times_.size();
  for (size_t k = 0; k < count;) {
    if (pair_times_[k].at_step) {
      ++k;
      continue;
    }
    size_t worst = count;
    double worst_slack = -kTolerance;
    for (; k < count && !pair_times_[k].at_step; ++k)
      if (!pair_used_[k])
        if (const double s = slack(x, pair_times_[k]); s < worst_slack) {
          worst_slack = s;
          worst = k;
        }
    if (worst < count) {
      pair_used_[worst] = 1;
      more.push_back(disjunction(pair_times_[worst]));
    }
  }
  return more;
}

std::string CollisionAvoidance::who() const {
  if (members_.size() == 1) return "vehicle \"" + members_.front().given.vehicle->id + "\"";
  std::string ids;
  for (const Member& m : members_) ids += (ids.empty() ? "" : ", ") + m.given.vehicle->id;
  return "the team (" + ids + ")";
}

solvers::BranchAndBoundResult CollisionAvoidance::run_branch_and_bound(const solvers::DisjunctiveQp& relaxed,
                                                                       const CollisionIncumbent& on_incumbent,
                                                                       double time_limit_s) {
  std::ostream* log = options_.search_log;
  if (log)
    *log << who() << ": " << relaxed.disjunctions.size() << " of "
         << obstacle_pairs_.size() + pair_times_.size()
         << " (obstacle, step) and (pair, time) disjunctions to start; costs below in the QP's units\n";
  // The disjunctions a node solution violates join the search (BranchAndBoundOptions::separate).
  auto separate = [&](const Eigen::VectorXd& x) {
    std::vector<solvers::Disjunction> more = take_violated(x);
    if (log && !more.empty()) *log << "  + " << more.size() << " disjunction(s) a node violated\n";
    return more;
  };
  // Every incumbent satisfies every disjunction: separation leaves none violated.
  auto offer = [&](const solvers::Incumbent& incumbent) {
    if (!on_incumbent) return;
    std::vector<Eigen::VectorXd> primals;
    for (size_t m = 0; m < members_.size(); ++m) primals.push_back(member_primal(incumbent.primal, m));
    on_incumbent(primals, objective_unit_ * incumbent.objective, objective_unit_ * incumbent.bound);
  };
  // Refinement times are separated lazily even when the steps are given at once.
  const bool separates =
      options_.lazy_obstacle_pairs || (problem_.team.refine_points > 0 && !pair_times_.empty());
  const CollisionOptions& collision = problem_.collision;
  using Separation = std::function<std::vector<solvers::Disjunction>(const Eigen::VectorXd&)>;
  return solvers::BranchAndBound({.time_limit_s = time_limit_s,
                                  .node_limit = collision.node_limit,
                                  .relative_gap = collision.relative_gap,
                                  .branching = options_.branching,
                                  .warm_start = options_.warm_start_nodes,
                                  .on_incumbent = offer,
                                  .interrupted = options_.interrupted,
                                  .separate = separates ? Separation(separate) : nullptr,
                                  .log = log,
                                  .log_interval_s = options_.search_log_interval_s})
      .solve(relaxed);
}

PlanStatus CollisionAvoidance::plan_status(const solvers::BranchAndBoundResult& result,
                                           std::string& message) const {
  switch (result.status) {
    case solvers::SearchStatus::kOptimal:
      return PlanStatus::kOptimal;
    case solvers::SearchStatus::kFeasible:
      return result.stopped_by == solvers::SearchStop::kTimeLimit ? PlanStatus::kTimeout
                                                                  : PlanStatus::kFeasible;
    case solvers::SearchStatus::kInfeasible:
      message = who() + ": no trajectory keeps out of the obstacles" +
                (members_.size() > 1 ? std::string(" and keeps every pair separated") : std::string()) +
                " at the " + std::to_string(problem_.collision.steps_per_segment) +
                " time steps per segment with these keyframes (and the time-step overlap)";
      return PlanStatus::kInfeasible;
    default:
      message = who() + ": the collision search found no plan within its limits (" + result.message + ")";
      return PlanStatus::kSolverFailed;
  }
}

CollisionSearchOutcome CollisionAvoidance::solve(const CollisionIncumbent& on_incumbent) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  CollisionSearchOutcome outcome;
  ObstacleSearch& search = outcome.search;
  count_variables(outcome);
  if (variables_ > kDenseVariableLimit) {
    outcome.message = who() + ": " + std::to_string(variables_) +
                      " variables are more than the branch and bound's dense QP takes (" +
                      std::to_string(kDenseVariableLimit) + "): use fewer segments, coefficients or vehicles";
    outcome.status = PlanStatus::kSolverFailed;
    return outcome;
  }
  build_convex();
  search.disjunctions = static_cast<int>(obstacle_pairs_.size()) + outcome.pair_steps;

  // The optimum without disjunctions: infeasible there means infeasible with them too.
  const solvers::QpResult root = solvers::DualActiveSetQp().solve(convex_);
  outcome.statistics.qp_iterations += root.iterations;
  if (!root.optimal()) {
    const bool infeasible = root.status == solvers::QpStatus::kInfeasible;
    search.status =
        infeasible ? solvers::SearchStatus::kInfeasible : solvers::SearchStatus::kNumericalFailure;
    outcome.message = who() + ": infeasible before any obstacle or separation is imposed: the keyframes, " +
                      "constraints" +
                      (problem_.collision.overlap
                           ? " and time-step overlap (7.6: consecutive steps within the vehicle's box size — "
                             "more collision.steps_per_segment for long segments)"
                           : "") +
                      " cannot all hold (" + root.brief() + ")";
    outcome.status = infeasible ? PlanStatus::kInfeasible : PlanStatus::kSolverFailed;
    return outcome;
  }
  solvers::DisjunctiveQp relaxed;
  relaxed.qp = convex_;
  relaxed.disjunctions = take_violated(root.primal);
  solvers::BranchAndBoundResult result;
  if (relaxed.disjunctions.empty()) {  // the unconstrained optimum keeps every disjunction already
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
  search.disjunctions_used = static_cast<int>(std::count(obstacle_used_.begin(), obstacle_used_.end(), 1) +
                                              std::count(pair_used_.begin(), pair_used_.end(), 1));
  for (size_t k = 0; k < pair_times_.size(); ++k)
    outcome.refined_steps += pair_used_[k] && !pair_times_[k].at_step;
  search.status = result.status;
  search.time_s = elapsed();
  search.time_to_first_s =
      result.time_to_first_s >= 0 ? time_before_search + result.time_to_first_s : search.time_s;
  search.time_to_optimal_s =
      result.time_to_optimal_s >= 0 ? time_before_search + result.time_to_optimal_s : search.time_s;
  search.cost = objective_unit_ * result.objective;
  search.bound = objective_unit_ * result.bound;
  search.gap = result.gap;
  SolveStatistics& statistics = outcome.statistics;
  statistics.qp_solver = QpSolverKind::kBranchAndBound;
  statistics.variables = variables_;
  statistics.constraints = static_cast<int>(convex_.equality_values.size());
  statistics.inequalities = static_cast<int>(convex_.inequality_values.size());
  statistics.qp_iterations += static_cast<int>(search.qp_iterations);
  outcome.status = plan_status(result, outcome.message);
  if (result.has_solution())
    for (size_t m = 0; m < members_.size(); ++m) outcome.primals.push_back(member_primal(result.primal, m));
  return outcome;
}

}  // namespace snapplan::planner
