#include "reference_obstacles.h"

#include "reference_min_snap.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/team.h"
#include "snapplan/planner/model/vehicle_model.h"
#include "snapplan/solvers/dual_active_set_qp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

namespace snapplan::testing {

using namespace planner;

namespace {

// A point of a disjunction: the position at a sample time t0, or control point j of the
// position on [t0, t1] in the power basis by Taylor expansion at t0 (exact for degree
// N = n − 1, and independent of the product's interpolation route):
//   r(t0 + u h) = Σ_m c_m uᵐ with c_m = hᵐ/m! r⁽ᵐ⁾(t0),   b_j = Σ_{m≤j} C(j, m)/C(N, m) c_m.
struct Point {
  double t0 = 0.0, t1 = 0.0;
  int control = -1;  // j; −1: a sample at t0
};

double binomial(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

// The rows of p = Σ_q sign_q r_q at the points of a disjunction, per axis, and which points
// the equalities fix (a row in their row space is a combination of the equality rows:
// degenerate as a QP row; its value is then known, λᵀb).
struct Points {
  std::vector<std::array<Eigen::RowVectorXd, 3>> rows;
  std::vector<std::optional<Eigen::Vector3d>> fixed;
};

class ReferenceRows {
 public:
  ReferenceRows(const solvers::DenseQp& qp, const std::vector<double>& times, int n, int block)
      : span_(qp.equality_matrix.transpose()), qp_(qp), times_(times), n_(n), block_(block) {}

  Eigen::RowVectorXd derivative(size_t q, double t, int a, int order) const {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(qp_.hessian.rows());
    row.segment((3 * static_cast<int>(q) + a) * block_, block_) =
        testing::reference_row(times_, n_, 0, t, order).cast<double>().transpose();
    return row;
  }
  Eigen::RowVectorXd position(size_t q, const Point& point, int a) const {
    if (point.control < 0) return derivative(q, point.t0, a, 0);
    const double h = point.t1 - point.t0;
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(qp_.hessian.rows());
    double factor = 1.0;  // hᵐ/m!
    for (int m = 0; m <= point.control; ++m) {
      row += binomial(point.control, m) / binomial(n_ - 1, m) * factor * derivative(q, point.t0, a, m);
      factor *= h / (m + 1);
    }
    return row;
  }
  Points points(const std::vector<Point>& points, const std::vector<std::pair<size_t, double>>& terms) const {
    Points out;
    for (const Point& point : points) {
      std::array<Eigen::RowVectorXd, 3> rows;
      Eigen::Vector3d value = Eigen::Vector3d::Zero();
      bool fixed = true;
      for (int a = 0; a < 3; ++a) {
        rows[a] = Eigen::RowVectorXd::Zero(qp_.hessian.rows());
        for (const auto& [q, sign] : terms) {
          const Eigen::RowVectorXd row = position(q, point, a);
          rows[a] += sign * row;
          const Eigen::VectorXd lambda = span_.solve(row.transpose());
          fixed = fixed && (qp_.equality_matrix.transpose() * lambda - row.transpose()).norm() <=
                               1e-9 * std::max(1.0, row.norm());
          value[a] += sign * lambda.dot(qp_.equality_values);
        }
      }
      out.rows.push_back(rows);
      out.fixed.push_back(fixed ? std::optional<Eigen::Vector3d>(value) : std::nullopt);
    }
    return out;
  }

 private:
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> span_;
  const solvers::DenseQp& qp_;
  const std::vector<double>& times_;
  int n_, block_;
};

// One alternative of a disjunction: d · p ≥ v at every point, as rows −d · p ≤ −v; a fixed
// point is checked here instead (false when the alternative fails there).
bool add_alternative(std::vector<Eigen::RowVectorXd>& rows, std::vector<double>& values,
                     const Eigen::Vector3d& direction, const std::vector<double>& value,
                     const Points& points) {
  std::vector<Eigen::RowVectorXd> own;
  std::vector<double> own_values;
  for (size_t i = 0; i < points.rows.size(); ++i) {
    if (const auto& p = points.fixed[i]) {
      if (direction.dot(*p) < value[i] - 1e-9) return false;
      continue;
    }
    Eigen::RowVectorXd row = -direction[0] * points.rows[i][0];
    for (int a = 1; a < 3; ++a) row -= direction[a] * points.rows[i][a];
    own.push_back(row);
    own_values.push_back(-value[i]);
  }
  rows.insert(rows.end(), own.begin(), own.end());
  values.insert(values.end(), own_values.begin(), own_values.end());
  return true;
}

solvers::Disjunction stacked(const std::vector<Eigen::RowVectorXd>& rows, const std::vector<double>& values,
                             const Points& points) {
  solvers::Disjunction d;
  d.rows_per_alternative =
      static_cast<int>(std::count(points.fixed.begin(), points.fixed.end(), std::nullopt));
  d.rows.resize(static_cast<Eigen::Index>(rows.size()), rows.empty() ? 0 : rows.front().size());
  d.values.resize(static_cast<Eigen::Index>(rows.size()));
  for (size_t r = 0; r < rows.size(); ++r) d.rows.row(r) = rows[r], d.values[r] = values[r];
  return d;
}

}  // namespace

ReferenceMiqp reference_obstacle_miqp(const Problem& problem) {
  const size_t vehicles = problem.vehicles.size();
  const int n = problem.basis.coefficients, k = problem.basis.minimize_derivative;
  std::vector<double> times;
  for (const Keyframe& keyframe : problem.vehicles[0].keyframes) times.push_back(keyframe.time);
  const int block = n * (static_cast<int>(times.size()) - 1),
            variables = 3 * block * static_cast<int>(vehicles);
  solvers::DenseQp qp;
  qp.hessian = Eigen::MatrixXd::Zero(variables, variables);
  qp.linear_cost = Eigen::VectorXd::Zero(variables);
  std::vector<Eigen::RowVectorXd> equalities;
  std::vector<double> equality_values;
  for (size_t q = 0; q < vehicles; ++q)
    for (int a = 0; a < 3; ++a) {
      const int column = (3 * static_cast<int>(q) + a) * block;
      std::vector<FixedValues> fixed;
      for (const Keyframe& keyframe : problem.vehicles[q].keyframes) fixed.push_back(keyframe.fixed[a]);
      const testing::ReferenceQp axis = testing::reference_qp(times, fixed, n, k);
      qp.hessian.block(column, column, block, block) =
          problem.vehicles[q].weight * axis.hessian.cast<double>();
      for (size_t r = 0; r < axis.rows.size(); ++r) {
        Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(variables);
        row.segment(column, block) = axis.rows[r].cast<double>().transpose();
        equalities.push_back(row);
        equality_values.push_back(static_cast<double>(axis.values[r]));
      }
    }
  qp.equality_matrix.resize(static_cast<Eigen::Index>(equalities.size()), variables);
  qp.equality_values.resize(static_cast<Eigen::Index>(equalities.size()));
  for (size_t r = 0; r < equalities.size(); ++r) {
    qp.equality_matrix.row(r) = equalities[r];
    qp.equality_values[r] = equality_values[r];
  }
  const CollisionOptions& collision = problem.collision;
  const int steps = collision.steps_per_segment;
  const double T = times[1] - times[0];
  const ReferenceRows reference(qp, times, n, block);
  const bool continuous = collision.guarantee == Guarantee::kContinuous;
  std::vector<Eigen::RowVectorXd> inequalities;
  std::vector<double> inequality_values;
  for (size_t q = 0; q < vehicles && collision.overlap && !problem.obstacles.empty() && !continuous; ++q) {
    const Eigen::Vector3d size(vehicle_model(problem.vehicles[q]).collision_box.data());
    for (int s = 0; s <= steps; ++s)
      for (int a = 0; a < 3; ++a) {
        const Eigen::RowVectorXd difference = reference.derivative(q, T * s / (steps + 1), a, 0) -
                                              reference.derivative(q, T * (s + 1) / (steps + 1), a, 0);
        inequalities.push_back(difference);
        inequalities.push_back(-difference);
        inequality_values.push_back(size[a]);
        inequality_values.push_back(size[a]);
      }
  }
  ReferenceMiqp miqp;
  miqp.qp = qp;
  miqp.qp.inequality_matrix.resize(static_cast<Eigen::Index>(inequalities.size()), variables);
  miqp.qp.inequality_values.resize(static_cast<Eigen::Index>(inequalities.size()));
  for (size_t r = 0; r < inequalities.size(); ++r) {
    miqp.qp.inequality_matrix.row(r) = inequalities[r];
    miqp.qp.inequality_values[r] = inequality_values[r];
  }
  // The points of each disjunction: every interior step (a face per step); the two steps of
  // each interval and refine_points times between (a face per interval); or the interval's
  // n control points (continuous).
  std::vector<std::vector<Point>> spans;
  const int refine = collision.refine_points;
  for (int s = 0; s <= steps && collision.per_interval; ++s) {
    std::vector<Point>& span = spans.emplace_back();
    const double t0 = T * s / (steps + 1), t1 = T * (s + 1) / (steps + 1);
    if (continuous)
      for (int j = 0; j < n; ++j) span.push_back({t0, t1, j});
    else
      for (int j = 0; j <= refine + 1; ++j) span.push_back({t0 + (t1 - t0) * j / (refine + 1.0), 0.0, -1});
  }
  for (int s = 1; s <= steps && !collision.per_interval; ++s)
    spans.push_back({{T * s / (steps + 1), 0.0, -1}});
  // A face's offset over a point's time: a sample's own; a control point's, the farthest the
  // face reaches over its interval (a constant velocity: at an end).
  auto offset = [&](const Obstacle& obstacle, const Eigen::Vector3d& size, int f, const Point& point) {
    const double at_t0 = obstacle.at(point.t0).inflated(size, collision.margin).offsets[f];
    if (point.control < 0) return at_t0;
    return std::max(at_t0, obstacle.at(point.t1).inflated(size, collision.margin).offsets[f]);
  };
  for (size_t q = 0; q < vehicles; ++q) {
    const Eigen::Vector3d size(vehicle_model(problem.vehicles[q]).collision_box.data());
    for (const Obstacle& obstacle : problem.obstacles)
      for (const std::vector<Point>& span : spans) {
        const Points points = reference.points(span, {{q, 1.0}});
        std::vector<Eigen::RowVectorXd> rows;
        std::vector<double> values;
        for (int f = 0; f < obstacle.shape.faces(); ++f) {
          std::vector<double> offsets;
          for (const Point& point : span) offsets.push_back(offset(obstacle, size, f, point));
          add_alternative(rows, values, obstacle.shape.normals.row(f).transpose(), offsets, points);
        }
        miqp.disjunctions.push_back(stacked(rows, values, points));
      }
  }
  // Pairs (7.8): |Δx| ≥ h, |Δy| ≥ h, Δz ≥ b_below_a, −Δz ≥ a_below_b on Δ = r_a − r_b.
  for (size_t a = 0; a < vehicles && problem.team.joint; ++a)
    for (size_t b = a + 1; b < vehicles; ++b) {
      const Separation rule = separation(problem, a, b);
      const std::pair<Eigen::Vector3d, double> sides[6] = {
          {Eigen::Vector3d::UnitX(), rule.horizontal}, {-Eigen::Vector3d::UnitX(), rule.horizontal},
          {Eigen::Vector3d::UnitY(), rule.horizontal}, {-Eigen::Vector3d::UnitY(), rule.horizontal},
          {Eigen::Vector3d::UnitZ(), rule.b_below_a},  {-Eigen::Vector3d::UnitZ(), rule.a_below_b}};
      for (const std::vector<Point>& span : spans) {
        const Points points = reference.points(span, {{a, 1.0}, {b, -1.0}});
        std::vector<Eigen::RowVectorXd> rows;
        std::vector<double> values;
        for (const auto& [direction, distance] : sides)
          add_alternative(rows, values, direction, std::vector<double>(span.size(), distance), points);
        miqp.disjunctions.push_back(stacked(rows, values, points));
      }
    }
  return miqp;
}

PlanAndReference plan_against_reference(const Problem& problem) {
  return {plan_keyframes(problem, {.obstacle_refinement_rounds = 0, .feasibility = false}),
          enumerate_assignments(reference_obstacle_miqp(problem)),
          plan_keyframes(problem, {.feasibility = false})};
}

double enumerate_assignments(const ReferenceMiqp& miqp) {
  const auto& disjunctions = miqp.disjunctions;
  std::vector<int> choice(disjunctions.size(), 0);
  double best = INFINITY;
  const Eigen::Index base = miqp.qp.inequality_matrix.rows();
  Eigen::Index added = 0;
  for (const auto& d : disjunctions) added += d.rows_per_alternative;
  for (;;) {
    solvers::DenseQp node = miqp.qp;
    node.inequality_matrix.conservativeResize(base + added, Eigen::NoChange);
    node.inequality_values.conservativeResize(base + added);
    Eigen::Index row = base;
    for (size_t d = 0; d < disjunctions.size(); ++d) {
      const int count = disjunctions[d].rows_per_alternative;
      node.inequality_matrix.middleRows(row, count) =
          disjunctions[d].rows.middleRows(choice[d] * count, count);
      node.inequality_values.segment(row, count) = disjunctions[d].values.segment(choice[d] * count, count);
      row += count;
    }
    const solvers::QpResult result = solvers::DualActiveSetQp().solve(node);
    if (result.optimal()) best = std::min(best, result.objective);
    size_t d = 0;
    while (d < disjunctions.size() && ++choice[d] == disjunctions[d].alternatives()) choice[d++] = 0;
    if (d == disjunctions.size()) return best;
  }
}

}  // namespace snapplan::testing
