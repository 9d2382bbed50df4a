#include "collision_avoidance.h"

#include "snapplan/planner/model/vehicle_model.h"
#include "snapplan/planner/polynomial/bernstein.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

namespace snapplan::planner {

namespace {

// An alternative's violation tolerance (m), as for the branch and bound's own rows.
constexpr double kTolerance = 1e-9;

// Index of the segment that holds t (the last one at the end).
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

bool moves(const Obstacle& obstacle) {
  return obstacle.velocity != std::array<double, 3>{} || !obstacle.path.empty();
}

// The position a keyframe at exactly time t fixes in x, y and z, if any.
std::optional<Eigen::Vector3d> fixed_position(const std::vector<Keyframe>& keyframes, double t) {
  for (const Keyframe& k : keyframes)
    if (k.time == t && k.fixed[0][0] && k.fixed[1][0] && k.fixed[2][0])
      return Eigen::Vector3d(*k.fixed[0][0], *k.fixed[1][0], *k.fixed[2][0]);
  return std::nullopt;
}

// The control points of a vehicle's position on [t0, t1] (inside one segment) and those its
// keyframes fix. At an end t_e with h = t_other − t_e, control point j (counted from that end)
// is b_j = Σ_{i≤j} C(j, i) (N − i)!/N! hⁱ r⁽ⁱ⁾(t_e) for degree N: it is a constant — a
// combination of the equality rows, which the QP must not get as a row (as a fixed step,
// disjunction()) — when the keyframe there fixes the orders 0 … j of x, y and z.
struct ControlPoints {
  std::vector<JointPositionQp::PositionRow> rows;
  std::vector<std::optional<Eigen::Vector3d>> fixed;
};
ControlPoints control_points(const Vehicle& vehicle, const JointPositionQp& joint, double t0, double t1) {
  const auto& keyframes = vehicle.keyframes;
  ControlPoints points{joint.control_point_positions(segment_at(keyframes, 0.5 * (t0 + t1)), t0, t1), {}};
  const int degree = static_cast<int>(points.rows.size()) - 1;
  points.fixed.resize(points.rows.size());
  for (const auto& [end, h] : {std::pair{t0, t1 - t0}, std::pair{t1, t0 - t1}}) {
    const auto keyframe = std::find_if(keyframes.begin(), keyframes.end(),
                                       [t = end](const Keyframe& k) { return k.time == t; });
    if (keyframe == keyframes.end()) continue;
    const auto& fixed = keyframe->fixed;
    for (int j = 0; j <= std::min(degree, kMaxFixedOrder); ++j) {
      if (!(fixed[0][j] && fixed[1][j] && fixed[2][j])) break;
      Eigen::Vector3d value = Eigen::Vector3d::Zero();
      double binomial = 1.0, factor = 1.0;  // C(j, i), (N − i)!/N! hⁱ
      for (int i = 0; i <= j; ++i) {
        value += binomial * factor * Eigen::Vector3d(*fixed[0][i], *fixed[1][i], *fixed[2][i]);
        binomial = binomial * (j - i) / (i + 1);
        factor *= h / (degree - i);
      }
      points.fixed[end == t0 ? j : degree - j] = value;
    }
  }
  return points;
}

// The alternative of d that x breaks least (the largest failure of its rows, each over its
// norm), as a disjunction of that one alternative: rows the search cannot branch on.
solvers::Disjunction kept_alternative(const solvers::Disjunction& d, const Eigen::VectorXd& x) {
  const int k = d.rows_per_alternative;
  const Eigen::VectorXd failure =
      (d.rows * x - d.values).cwiseQuotient(d.rows.rowwise().norm().cwiseMax(1e-300));
  int best = 0;
  for (int i = 1; i < d.alternatives(); ++i)
    if (failure.segment(i * k, k).maxCoeff() < failure.segment(best * k, k).maxCoeff()) best = i;
  return {d.rows.middleRows(best * k, k), d.values.segment(best * k, k), k};
}

}  // namespace

CollisionAvoidance::CollisionAvoidance(const Problem& problem, std::vector<SearchVehicle> vehicles,
                                       const PlanOptions& options, CollisionSteps steps)
    : problem_(problem), options_(options) {
  const int n_k = problem.collision.steps_per_segment;
  for (size_t q = 0; q < vehicles.size(); ++q) {
    add_member(vehicles[q], steps.vehicles.empty() ? collision_steps(*vehicles[q].vehicle, n_k)
                                                   : std::move(steps.vehicles[q]));
    if (!steps.added_vehicles.empty()) members_.back().added = std::move(steps.added_vehicles[q]);
  }
  double largest = 0.0;
  for (const Member& m : members_) largest = std::max(largest, m.given.vehicle->weight * m.given.cost_factor);
  objective_unit_ = largest > 0.0 ? largest : 1.0;
  for (Member& m : members_) m.weight = m.given.vehicle->weight * m.given.cost_factor / objective_unit_;
  for (size_t a = 0; a < members_.size(); ++a)
    for (size_t b = a + 1; b < members_.size(); ++b, ++pair_slots_)
      add_pair(a, b, pair_slots_,
               steps.pairs.empty() ? common_steps(collision_steps(*vehicles[a].vehicle, n_k),
                                                  collision_steps(*vehicles[b].vehicle, n_k))
                                   : std::move(steps.pairs[pair_slots_]));
  for (Pair& pair : pairs_)
    if (!steps.added_pairs.empty()) pair.added = std::move(steps.added_pairs[pair.index]);
  add_items();
}

void CollisionAvoidance::add_member(const SearchVehicle& vehicle, std::vector<double> given_steps) {
  Member m;
  m.given = vehicle;
  m.steps = std::move(given_steps);
  m.offset = variables_;
  m.variables = 3 * vehicle.joint->block();
  variables_ += m.variables;
  m.size = Eigen::Vector3d(vehicle_model(*vehicle.vehicle).collision_box.data());
  const auto& keyframes = vehicle.vehicle->keyframes;
  const std::vector<double>& steps = m.steps;
  if (continuous()) {
    for (size_t k = 0; k + 1 < steps.size(); ++k) {
      const ControlPoints points = control_points(*vehicle.vehicle, *vehicle.joint, steps[k], steps[k + 1]);
      add_interval(m.grid, steps[k], steps[k + 1], points.rows, {}, points.fixed);
    }
  } else {
    for (const EnforcedTime& e : with_refinement(steps, problem_.collision.refine_points))
      add_point(m.grid, e, vehicle.joint->position_row(segment_at(keyframes, e.time), e.time), std::nullopt,
                fixed_position(keyframes, e.time));
  }
  members_.push_back(std::move(m));
}

void CollisionAvoidance::add_pair(size_t a, size_t b, size_t index, std::vector<double> given_steps) {
  const Member &ma = members_[a], &mb = members_[b];
  Pair pair{a, b, std::move(given_steps), {}, index, separation(problem_, ma.given.index, mb.given.index),
            {}};
  const Vehicle &va = *ma.given.vehicle, &vb = *mb.given.vehicle;
  const std::vector<double>& steps = pair.steps;
  auto difference = [](const std::optional<Eigen::Vector3d>& pa, const std::optional<Eigen::Vector3d>& pb) {
    return pa && pb ? std::optional<Eigen::Vector3d>(*pa - *pb) : std::nullopt;
  };
  if (continuous()) {
    for (size_t k = 0; k + 1 < steps.size(); ++k) {
      const double t0 = steps[k], t1 = steps[k + 1];
      const ControlPoints pa = control_points(va, *ma.given.joint, t0, t1);
      const ControlPoints pb = control_points(vb, *mb.given.joint, t0, t1);
      std::vector<std::optional<Eigen::Vector3d>> fixed;
      for (size_t j = 0; j < pa.fixed.size(); ++j) fixed.push_back(difference(pa.fixed[j], pb.fixed[j]));
      add_interval(pair.grid, t0, t1, pa.rows, pb.rows, fixed);
    }
  } else {
    for (const EnforcedTime& e : with_refinement(steps, problem_.collision.refine_points))
      add_point(pair.grid, e, ma.given.joint->position_row(segment_at(va.keyframes, e.time), e.time),
                mb.given.joint->position_row(segment_at(vb.keyframes, e.time), e.time),
                difference(fixed_position(va.keyframes, e.time), fixed_position(vb.keyframes, e.time)));
  }
  if (!pair.grid.times.empty()) pairs_.push_back(std::move(pair));
}

void CollisionAvoidance::add_point(Grid& grid, const EnforcedTime& time, const PositionRow& a,
                                   const std::optional<PositionRow>& b,
                                   const std::optional<Eigen::Vector3d>& fixed) {
  grid.times.push_back(time.time);
  grid.spans.emplace_back(time.time, time.time);
  grid.at_step.push_back(time.at_step);
  grid.a.push_back(a);
  if (b) grid.b.push_back(*b);
  grid.fixed.push_back(fixed);
}

// Control point j stands for the interval [t0, t1]: a moving obstacle's face is taken where
// it reaches farthest over the interval. Its time is its Greville abscissa t0 + j/N (t1 − t0)
// (where the control point sits along the curve); the first is the step t0.
void CollisionAvoidance::add_interval(Grid& grid, double t0, double t1, const std::vector<PositionRow>& a,
                                      const std::vector<PositionRow>& b,
                                      const std::vector<std::optional<Eigen::Vector3d>>& fixed) {
  const size_t degree = a.size() - 1;
  for (size_t j = 0; j <= degree; ++j) {
    add_point(grid, {t0 + (t1 - t0) * static_cast<double>(j) / static_cast<double>(degree), j == 0}, a[j],
              b.empty() ? std::nullopt : std::optional<PositionRow>(b[j]), fixed[j]);
    grid.spans.back() = {t0, t1};
  }
}

// Per interval between consecutive steps (per_interval), else per step, for every obstacle
// of every vehicle and for every pair.
void CollisionAvoidance::add_items() {
  const bool per_interval = problem_.collision.per_interval;
  auto for_each_span = [&](const Grid& grid, const auto& add) {
    std::vector<size_t> steps;
    for (size_t i = 0; i < grid.times.size(); ++i)
      if (grid.at_step[i]) steps.push_back(i);
    if (continuous())  // an interval's control points, from its step to the next interval's
      for (size_t k = 0; k < steps.size(); ++k)
        add(steps[k], (k + 1 < steps.size() ? steps[k + 1] : grid.times.size()) - steps[k]);
    else if (!per_interval)  // a step where the keyframes fix the position is decided by validation
      for (size_t step : steps) {
        if (!grid.fixed[step]) add(step, size_t{1});
      }
    else
      for (size_t k = 0; k + 1 < steps.size(); ++k) add(steps[k], steps[k + 1] - steps[k] + 1);
  };
  for (size_t m = 0; m < members_.size(); ++m)
    for (size_t o = 0; o < problem_.obstacles.size(); ++o) {
      const size_t table = face_offsets_.size();
      const Obstacle& obstacle = problem_.obstacles[o];
      const size_t faces = static_cast<size_t>(obstacle.shape.faces());
      // Inflated face offsets at every grid point of the vehicle (once for a static obstacle).
      const Grid& grid = members_[m].grid;
      for (const auto& span :
           moves(obstacle) ? grid.spans : std::vector<std::pair<double, double>>{{0.0, 0.0}}) {
        const Eigen::VectorXd offsets =
            obstacle.inflated_offsets(members_[m].size, problem_.collision.margin, span.first, span.second);
        face_offsets_.insert(face_offsets_.end(), offsets.data(), offsets.data() + offsets.size());
      }
      for_each_span(grid, [&](size_t first, size_t count) {
        items_.push_back({false, m, o, first, count, table, moves(obstacle) ? faces : 0, false});
      });
    }
  for (size_t p = 0; p < pairs_.size(); ++p)
    for_each_span(pairs_[p].grid, [&](size_t first, size_t count) {
      items_.push_back({true, p, 0, first, count, 0, 0, false});
    });
  used_.assign(items_.size(), 0);
}

bool CollisionAvoidance::continuous() const { return problem_.collision.guarantee == Guarantee::kContinuous; }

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
  for (const Pair& pair : pairs_)
    for (size_t i = 0; i < pair.grid.times.size(); ++i) {
      if (!pair.grid.at_step[i]) continue;
      ++outcome.pair_steps;
      if (!(at_keyframe(members_[pair.a], pair.grid.times[i]) &&
            at_keyframe(members_[pair.b], pair.grid.times[i]))) {
        outcome.n_b_vehicles += 6;
        search.face_binaries += 6;
      }
    }
  search.n_b = outcome.n_b_obstacles + outcome.n_b_vehicles;
}

// Each vehicle's QP in its own columns, its cost weighted (7.7); then, with obstacles, the
// time-step overlap (7.6): |r_a(t_k) − r_a(t_{k+1})| ≤ l_a between consecutive steps of a
// vehicle.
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
  // (7.6) keeps a vehicle from jumping over a thin obstacle between steps: without
  // obstacles it has nothing to do.
  // Continuous: the path between steps keeps out already, so no jump can pass an obstacle.
  if (!problem_.collision.overlap || problem_.obstacles.empty() || continuous()) return;
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> values;
  for (const Member& m : members_) {
    const Grid& g = m.grid;
    for (size_t s = 0, next = 0; s < g.times.size(); s = next) {
      for (next = s + 1; next < g.times.size() && !g.at_step[next];) ++next;
      if (next >= g.times.size()) break;
      for (int a = 0; a < 3; ++a) {
        Eigen::RowVectorXd difference = Eigen::RowVectorXd::Zero(variables_);
        const double constant = g.a[s].add_to(difference, m.offset, Eigen::Vector3d::Unit(a), 1.0) +
                                g.a[next].add_to(difference, m.offset, Eigen::Vector3d::Unit(a), -1.0);
        rows.push_back(difference);
        values.push_back(m.size[a] - constant);
        rows.push_back(-difference);
        values.push_back(m.size[a] + constant);
      }
    }
  }
  append_rows(convex_, rows, values);
}

Eigen::VectorXd CollisionAvoidance::member_primal(const Eigen::VectorXd& x, size_t m) const {
  return x.segment(members_[m].offset, members_[m].variables);
}

int CollisionAvoidance::alternatives(const Item& item) const {
  return item.pair ? 6 : problem_.obstacles[item.obstacle].shape.faces();
}

std::pair<Eigen::Vector3d, double> CollisionAvoidance::side(const Item& item, int alternative,
                                                            size_t i) const {
  if (!item.pair) {  // outside face f: n_f · r ≥ s_f
    const Eigen::MatrixXd& normals = problem_.obstacles[item.obstacle].shape.normals;
    return {normals.row(alternative).transpose(),
            face_offsets_[item.offsets + (item.first + i) * item.offset_stride + alternative]};
  }
  const Separation& rule = pairs_[item.owner].rule;
  static const std::array<Eigen::Vector3d, 6> directions = {
      Eigen::Vector3d::UnitX(),  -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
      -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ()};
  const double distances[6] = {rule.horizontal, rule.horizontal, rule.horizontal,
                               rule.horizontal, rule.b_below_a,  rule.a_below_b};
  return {directions[alternative], distances[alternative]};
}

CollisionAvoidance::Positions CollisionAvoidance::positions(const Eigen::VectorXd& x) const {
  Positions at;
  for (const Member& m : members_) {
    auto& p = at.emplace_back();
    if (problem_.obstacles.empty()) continue;
    for (const PositionRow& row : m.grid.a) p.push_back(row.at(x.segment(m.offset, m.variables)));
  }
  for (const Pair& pair : pairs_) {
    auto& p = at.emplace_back();
    const Member &a = members_[pair.a], &b = members_[pair.b];
    for (size_t i = 0; i < pair.grid.times.size(); ++i)
      p.push_back(pair.grid.a[i].at(x.segment(a.offset, a.variables)) -
                  pair.grid.b[i].at(x.segment(b.offset, b.variables)));
  }
  return at;
}

std::pair<int, double> CollisionAvoidance::nearest(const Positions& at, const Item& item) const {
  const std::vector<Eigen::Vector3d>& relative = at[item.pair ? members_.size() + item.owner : item.owner];
  std::pair<int, double> best{0, std::numeric_limits<double>::infinity()};
  for (int alternative = 0; alternative < alternatives(item); ++alternative) {
    double worst = -std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < item.count && worst < best.second; ++i) {
      const auto [direction, value] = side(item, alternative, i);
      worst = std::max(worst, value - direction.dot(relative[item.first + i]));
    }
    if (worst < best.second) best = {alternative, worst};
  }
  return best;
}

// Alternative s: d_s · (r_a − r_b) ≥ v_s at every point, as −d_s · (r_a − r_b) ≤ −v_s. At a
// point the keyframes fix, no row: an alternative that fails there is left out (one that
// holds there always exists: validation keeps keyframes out of obstacles and rules).
solvers::Disjunction CollisionAvoidance::disjunction(const Item& item) const {
  const Grid& grid = item.pair ? pairs_[item.owner].grid : members_[item.owner].grid;
  std::vector<size_t> free_points;
  for (size_t i = 0; i < item.count; ++i)
    if (!grid.fixed[item.first + i]) free_points.push_back(i);
  std::vector<int> kept;
  for (int alternative = 0; alternative < alternatives(item); ++alternative) {
    bool holds = true;
    for (size_t i = 0; i < item.count && holds; ++i)
      if (const auto& p = grid.fixed[item.first + i]) {
        const auto [direction, value] = side(item, alternative, i);
        holds = direction.dot(*p) - value >= -kTolerance;
      }
    if (holds) kept.push_back(alternative);
  }
  if (kept.empty() && continuous()) {
    // No face holds at the control points the keyframes fix: this restriction cannot hold
    // (search_collisions then splits the intervals, which moves those points nearer the
    // keyframe). One alternative that no x meets, 0 ≤ −1.
    solvers::Disjunction none;
    none.rows_per_alternative = 1;
    none.rows = Eigen::MatrixXd::Zero(1, variables_);
    none.values = Eigen::VectorXd::Constant(1, -1.0);
    return none;
  }
  if (kept.empty())  // both ends fixed and no common alternative: impose the free points only
    for (int alternative = 0; alternative < alternatives(item); ++alternative) kept.push_back(alternative);
  const int count = static_cast<int>(free_points.size());
  solvers::Disjunction d;
  d.rows_per_alternative = count;
  d.rows = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(kept.size()) * count, variables_);
  d.values.resize(d.rows.rows());
  for (size_t k = 0; k < kept.size(); ++k)
    for (int j = 0; j < count; ++j) {
      const int alternative = kept[k];
      const size_t i = free_points[j];
      const auto [direction, value] = side(item, alternative, i);
      const Eigen::Index r = static_cast<Eigen::Index>(k) * count + j;
      Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(variables_);
      double constant = 0.0;
      if (item.pair) {
        const Pair& pair = pairs_[item.owner];
        constant = pair.grid.a[item.first + i].add_to(row, members_[pair.a].offset, -direction, 1.0) +
                   pair.grid.b[item.first + i].add_to(row, members_[pair.b].offset, -direction, -1.0);
      } else {
        const Member& m = members_[item.owner];
        constant = m.grid.a[item.first + i].add_to(row, m.offset, -direction, 1.0);
      }
      d.rows.row(r) = row;
      d.values[r] = -value - constant;
    }
  return d;
}

std::vector<solvers::Disjunction> CollisionAvoidance::take_violated(const Eigen::VectorXd& x) {
  std::vector<solvers::Disjunction> more;
  const Positions at = positions(x);
  for (size_t k = 0; k < items_.size(); ++k)
    if (!used_[k] && (!options_.lazy_obstacle_pairs || violation(at, items_[k]) > kTolerance)) {
      used_[k] = 1;
      more.push_back(near_.size() > 0 && !split_now(items_[k])
                         ? kept_alternative(disjunction(items_[k]), near_)
                         : disjunction(items_[k]));
    }
  if (more.empty() && !problem_.collision.per_interval && problem_.collision.refine_points > 0)
    refine(at, more);
  return more;
}

// Per step, every step kept: in each interval between two steps, the refinement time where
// x breaks an obstacle (each one) or a pair's rule worst joins the search.
void CollisionAvoidance::refine(const Positions& at, std::vector<solvers::Disjunction>& more) {
  const size_t base_items = items_.size();
  for (size_t k = 0; k < base_items; ++k) {
    const Item& step = items_[k];
    if (step.refinement) continue;
    const Grid& grid = step.pair ? pairs_[step.owner].grid : members_[step.owner].grid;
    Item candidate = step;
    candidate.refinement = true;
    size_t worst = 0;
    double worst_violation = kTolerance;
    for (size_t i = step.first + 1; i < grid.times.size() && !grid.at_step[i]; ++i) {
      candidate.first = i;
      if (const double v = violation(at, candidate); v > worst_violation) worst_violation = v, worst = i;
    }
    if (worst == 0) continue;
    candidate.first = worst;
    items_.push_back(candidate);
    used_.push_back(1);
    more.push_back(disjunction(candidate));
  }
}

// The rule of JointPositionQp::refine for corridors and bounds, on an interval's chosen
// alternative: an interior control point k at its bound whose path, at its Greville point k/N,
// keeps more than `tolerance` beyond it (the end points are the path's own positions: binding
// there is the obstacle, not the hull).
// The alternative that holds at `at` with the most slack is at its bound (to 1e-9 relative)
// at one of the interval's control points: the restriction binds there. At an interior
// control point that is the hull bulging beyond the curve (as for corridors,
// JointPositionQp::refine); at an end, a step (where the curve is its control point), the
// path may be in true contact, or held by the one face per interval, whose change must wait
// for a step in the region outside both faces (the path rounds a corner at a step time).
// Halving the interval relaxes the latter two; a true contact stays active, and the rounds'
// cost rule (search_collisions) ends the refinement where halving no longer helps.
// Never-violated items are not asked: their rows are not in the QP.
bool CollisionAvoidance::binds(const Positions& at, const Item& item) const {
  const std::vector<Eigen::Vector3d>& points = at[item.pair ? members_.size() + item.owner : item.owner];
  const int chosen = nearest(at, item).first;
  for (size_t i = 0; i < item.count; ++i) {
    const auto [direction, value] = side(item, chosen, i);
    if (direction.dot(points[item.first + i]) - value <= 1e-9 * (1.0 + std::abs(value))) return true;
  }
  return false;
}

std::optional<CollisionSteps> CollisionAvoidance::binding_steps(int& split) const {
  split = 0;
  if (!continuous() || solution_.size() == 0) return std::nullopt;
  const Positions at = positions(solution_);
  std::vector<std::vector<double>> middles(members_.size() + pairs_.size());  // members, then pairs
  for (size_t k = 0; k < items_.size(); ++k)
    if (used_[k] && binds(at, items_[k])) {
      const Item& item = items_[k];
      const auto& span = (item.pair ? pairs_[item.owner].grid : members_[item.owner].grid).spans[item.first];
      middles[item.pair ? members_.size() + item.owner : item.owner].push_back(0.5 *
                                                                               (span.first + span.second));
    }
  auto with_middles = [&](std::vector<double> steps, std::vector<double>& more) {
    std::sort(more.begin(), more.end());
    more.erase(std::unique(more.begin(), more.end()), more.end());
    split += static_cast<int>(more.size());
    steps.insert(steps.end(), more.begin(), more.end());
    std::sort(steps.begin(), steps.end());
    return steps;
  };
  CollisionSteps steps;
  for (size_t m = 0; m < members_.size(); ++m) {
    steps.vehicles.push_back(with_middles(members_[m].steps, middles[m]));
    steps.added_vehicles.push_back(std::move(middles[m]));
  }
  steps.pairs.resize(pair_slots_);
  steps.added_pairs.resize(pair_slots_);
  for (size_t p = 0; p < pairs_.size(); ++p) {
    steps.pairs[pairs_[p].index] = with_middles(pairs_[p].steps, middles[members_.size() + p]);
    steps.added_pairs[pairs_[p].index] = std::move(middles[members_.size() + p]);
  }
  if (split == 0) return std::nullopt;
  return steps;
}

std::string CollisionAvoidance::who() const {
  if (members_.size() == 1) return "vehicle \"" + members_.front().given.vehicle->id + "\"";
  std::string ids;
  for (const Member& m : members_) ids += (ids.empty() ? "" : ", ") + m.given.vehicle->id;
  return "the team (" + ids + ")";
}

solvers::BranchAndBoundResult CollisionAvoidance::run_branch_and_bound(const solvers::DisjunctiveQp& relaxed,
                                                                       const CollisionIncumbent& on_incumbent,
                                                                       double time_limit_s,
                                                                       const Eigen::VectorXd& start) {
  std::ostream* log = options_.search_log;
  if (log)
    *log << who() << ": " << relaxed.disjunctions.size() << " of " << items_.size()
         << " disjunctions (obstacles and pairs) to start; costs below in the QP's units\n";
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
  const bool separates = options_.lazy_obstacle_pairs ||
                         (!problem_.collision.per_interval && problem_.collision.refine_points > 0);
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
                                  .start = start,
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
                (continuous() ? " along the whole path, one face per interval between the " : " at the ") +
                std::to_string(problem_.collision.steps_per_segment) +
                " time steps per segment with these keyframes" +
                (problem_.collision.overlap && !problem_.obstacles.empty() && !continuous()
                     ? " (and the time-step overlap)"
                     : "");
      if (continuous())
        message +=
            " (held at the Bernstein control points of each interval: a sufficient condition, which "
            "more collision.steps_per_segment makes tighter)";
      else if (problem_.collision.per_interval)
        message +=
            "; one face per interval between steps: a face can change only at a step, so with few "
            "steps there may be no way round (more collision.steps_per_segment)";
      return PlanStatus::kInfeasible;
    default:
      message = who() + ": the collision search found no plan within its limits (" + result.message + ")";
      return PlanStatus::kSolverFailed;
  }
}

bool CollisionAvoidance::split_now(const Item& item) const {
  const std::vector<double>& added = item.pair ? pairs_[item.owner].added : members_[item.owner].added;
  const Grid& grid = item.pair ? pairs_[item.owner].grid : members_[item.owner].grid;
  const auto [t0, t1] = grid.spans[item.first];
  return std::binary_search(added.begin(), added.end(), t0) ||
         std::binary_search(added.begin(), added.end(), t1);
}

CollisionSearchOutcome CollisionAvoidance::solve_near(const Eigen::VectorXd& start) {
  near_ = start;
  CollisionSearchOutcome outcome = solve(nullptr, start);
  near_.resize(0);
  return outcome;
}

CollisionSearchOutcome CollisionAvoidance::solve(const CollisionIncumbent& on_incumbent,
                                                 const Eigen::VectorXd& start) {
  const auto began = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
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
  search.disjunctions = static_cast<int>(items_.size());
  search.guarantee = problem_.collision.guarantee;
  search.steps_per_segment = problem_.collision.steps_per_segment;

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
                                  std::max(problem_.collision.time_limit_s - elapsed(), 0.0), start);
    search.rounds = 1 + result.separations;
    search.nodes = result.nodes;
    search.qp_iterations = result.qp_iterations;
    search.incumbents = result.incumbents;
  }
  const double time_before_search = elapsed() - result.time_s;
  search.disjunctions_used = static_cast<int>(std::count(used_.begin(), used_.end(), 1));
  for (const Item& item : items_)
    if (item.refinement) (item.pair ? outcome.refined_steps : search.refined) += 1;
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
  solution_ = result.has_solution() ? result.primal : Eigen::VectorXd();
  return outcome;
}

namespace {

// The work of two searches, one after the other, in `later`.
void add_work(const ObstacleSearch& earlier, ObstacleSearch& later) {
  later.nodes += earlier.nodes;
  later.qp_iterations += earlier.qp_iterations;
  later.time_s += earlier.time_s;
}

// `later`, searched after `earlier`, replaces it: its times count from the first search's start.
void replaces(const ObstacleSearch& earlier, ObstacleSearch& later) {
  const bool found_before = earlier.incumbents > 0 || earlier.status == solvers::SearchStatus::kOptimal;
  later.time_to_first_s = found_before ? earlier.time_to_first_s : earlier.time_s + later.time_to_first_s;
  later.time_to_optimal_s = later.incumbents > 0 || !found_before ? earlier.time_s + later.time_to_optimal_s
                                                                  : earlier.time_to_optimal_s;
  later.incumbents += earlier.incumbents;
  add_work(earlier, later);
}

// The counts of (7.9)–(7.10) stay those of collision.steps_per_segment (as refined where it
// was infeasible), not of the intervals split where the restriction binds.
void keep_thesis_counts(const CollisionSearchOutcome& from, CollisionSearchOutcome& to) {
  to.n_b_obstacles = from.n_b_obstacles;
  to.n_b_vehicles = from.n_b_vehicles;
  to.pair_steps = from.pair_steps;
  to.search.n_b = from.search.n_b;
  to.search.face_binaries = from.search.face_binaries;
}

Eigen::VectorXd joint_primal(const std::vector<Eigen::VectorXd>& primals) {
  Eigen::Index size = 0;
  for (const Eigen::VectorXd& p : primals) size += p.size();
  Eigen::VectorXd joint(size);
  Eigen::Index offset = 0;
  for (const Eigen::VectorXd& p : primals) {
    joint.segment(offset, p.size()) = p;
    offset += p.size();
  }
  return joint;
}

// The refinements of search_collisions, on one clock: collision.time_limit_s from the start.
class RefinedSearch {
 public:
  RefinedSearch(const Problem& problem, const std::vector<SearchVehicle>& vehicles,
                const PlanOptions& options, const CollisionIncumbent& on_incumbent)
      : problem_(problem),
        vehicles_(vehicles),
        options_(options),
        on_incumbent_(on_incumbent),
        refined_(problem) {}

  CollisionSearchOutcome run() {
    search_ = std::make_unique<CollisionAvoidance>(refined_, vehicles_, options_);
    outcome_ = search_->solve(on_incumbent_);
    refine_infeasible();
    split_where_binding();
    return std::move(outcome_);
  }

 private:
  double left() const {
    return problem_.collision.time_limit_s -
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  bool stopped() const { return !(left() > 0.0) || (options_.interrupted && options_.interrupted()); }

  // An infeasible continuous restriction: every interval halved, up to kRefinements times. When
  // the clock leaves no time for a refinement that would run, the restriction, not the
  // problem, was infeasible: kSolverFailed.
  void refine_infeasible() {
    const bool continuous = problem_.collision.guarantee == Guarantee::kContinuous;
    std::string tried = std::to_string(problem_.collision.steps_per_segment);
    auto refinable = [&](int round) {
      return round < kRefinements && continuous && outcome_.status == PlanStatus::kInfeasible &&
             2 * refined_.collision.steps_per_segment + 1 <= kMaxRefinedSteps;
    };
    int round = 0;
    for (; refinable(round) && !stopped(); ++round) {
      refined_.collision.steps_per_segment = 2 * refined_.collision.steps_per_segment + 1;
      refined_.collision.time_limit_s = left();
      const ObstacleSearch before = outcome_.search;
      search_ = std::make_unique<CollisionAvoidance>(refined_, vehicles_, options_);
      outcome_ = search_->solve(on_incumbent_);
      replaces(before, outcome_.search);
      tried += ", " + std::to_string(refined_.collision.steps_per_segment);
      if (outcome_.status == PlanStatus::kInfeasible)
        outcome_.message += " (refined from " + tried + " steps per segment)";
    }
    if (refinable(round)) {
      outcome_.status = PlanStatus::kSolverFailed;
      outcome_.message =
          search_->who() + ": the time limit (collision.time_limit_s) stopped the refinement to " +
          std::to_string(2 * refined_.collision.steps_per_segment + 1) +
          " steps per segment, so the problem is not shown infeasible; so far: " + outcome_.message;
    }
  }

  // Where the restriction binds the optimum, those intervals are split; the search near the
  // optimum (only the new intervals branch) says whether that gains, and the full search
  // runs from what it found (a solution of the finer restriction): the header says when it
  // stops. Only a closed round's optimum is passed on as an incumbent (a dropped round's are
  // not plans). A round the clock cuts short (before it starts, or while it searches) would
  // have gone on with more time: the plan is then the last proven optimum, but not the one
  // these limits give, and its status says so (kTimeout): an `optimal` never depends on the
  // clock.
  void split_where_binding() {
    bool cut_by_time = false;
    long budget = 2 * std::max(outcome_.search.nodes, 25L);
    for (int round = 0; round < options_.obstacle_refinement_rounds &&
                        outcome_.status == PlanStatus::kOptimal && budget > 0 && !cut_by_time;
         ++round) {
      int split = 0;
      std::optional<CollisionSteps> steps = search_->binding_steps(split);
      if (!steps) break;
      cut_by_time = stopped();
      if (!cut_by_time) cut_by_time = !split_round(std::move(*steps), split, budget);
    }
    if (cut_by_time) outcome_.status = PlanStatus::kTimeout;
  }

  // One round of split_where_binding: false when the clock stopped one of its searches.
  bool split_round(CollisionSteps steps, int split, long& budget) {
    refined_.collision.time_limit_s = left();
    refined_.collision.node_limit = std::min(problem_.collision.node_limit, budget);
    const double cost = outcome_.search.cost;
    CollisionSearchOutcome near =
        CollisionAvoidance(refined_, vehicles_, options_, steps).solve_near(joint_primal(outcome_.primals));
    budget -= near.search.nodes;
    add_work(near.search, outcome_.search);
    if (near.status != PlanStatus::kOptimal && stopped()) return false;
    if (near.primals.empty() || !(near.search.cost < (1.0 - options_.obstacle_refinement_tolerance) * cost) ||
        budget <= 0) {
      budget = 0;
      return true;
    }
    refined_.collision.time_limit_s = left();
    refined_.collision.node_limit = std::min(problem_.collision.node_limit, budget);
    steps.added_vehicles.clear();
    steps.added_pairs.clear();
    auto finer = std::make_unique<CollisionAvoidance>(refined_, vehicles_, options_, std::move(steps));
    CollisionSearchOutcome next = finer->solve(nullptr, joint_primal(near.primals));
    budget -= next.search.nodes;
    if (next.status != PlanStatus::kOptimal || !(next.search.cost <= cost)) {
      add_work(next.search, outcome_.search);
      const bool cut = next.status != PlanStatus::kOptimal && stopped();
      budget = 0;
      return !cut;
    }
    replaces(outcome_.search, next.search);
    keep_thesis_counts(outcome_, next);
    next.search.split_rounds = outcome_.search.split_rounds + 1;
    next.search.split_intervals = outcome_.search.split_intervals + split;
    if (on_incumbent_) on_incumbent_(next.primals, next.search.cost, next.search.bound);
    outcome_ = std::move(next);
    search_ = std::move(finer);
    return true;
  }

  const Problem& problem_;
  const std::vector<SearchVehicle>& vehicles_;
  const PlanOptions& options_;
  const CollisionIncumbent& on_incumbent_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  Problem refined_;  // the collision options and steps of the search that runs
  std::unique_ptr<CollisionAvoidance> search_;
  CollisionSearchOutcome outcome_;
};

}  // namespace

CollisionSearchOutcome search_collisions(const Problem& problem, const std::vector<SearchVehicle>& vehicles,
                                         const PlanOptions& options, const CollisionIncumbent& on_incumbent) {
  return RefinedSearch(problem, vehicles, options, on_incumbent).run();
}

}  // namespace snapplan::planner
