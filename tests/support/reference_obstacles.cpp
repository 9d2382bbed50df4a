#include "reference_obstacles.h"

#include "reference_min_snap.h"
#include "snapplan/planner/model/team.h"
#include "snapplan/planner/model/vehicle_model.h"
#include "snapplan/solvers/dual_active_set_qp.h"

#include <algorithm>
#include <cmath>

namespace snapplan::testing {

using namespace planner;

namespace {

// One alternative of a disjunction: the half-spaces d · p ≥ v at several times, as rows
// −d · p(t) ≤ −v on the variables; p(t) = Σ_q sign_q r_q(t) from position_row(q, t, axis).
// At the keyframes (t = 0 and the end) p is fixed: checked here instead of a row (a row
// there is a combination of the equality rows); false when the alternative fails there.
template <class PositionRow>
bool add_alternative(std::vector<Eigen::RowVectorXd>& rows, std::vector<double>& values,
                     const Eigen::Vector3d& direction, const std::vector<double>& value,
                     const std::vector<double>& times, const std::vector<std::pair<size_t, double>>& terms,
                     const PositionRow& position_row, const Problem& problem) {
  std::vector<Eigen::RowVectorXd> own;
  std::vector<double> own_values;
  for (size_t i = 0; i < times.size(); ++i) {
    const auto& keyframes = problem.vehicles[0].keyframes;
    const bool at_keyframe = times[i] == keyframes.front().time || times[i] == keyframes.back().time;
    if (at_keyframe) {
      const size_t k = times[i] == keyframes.front().time ? 0 : keyframes.size() - 1;
      double p = 0.0;
      for (const auto& [q, sign] : terms)
        for (int a = 0; a < 3; ++a) p += sign * direction[a] * *problem.vehicles[q].keyframes[k].fixed[a][0];
      if (p < value[i] - 1e-9) return false;
      continue;
    }
    Eigen::RowVectorXd row = position_row(0, times[i], 0) * 0.0;
    for (const auto& [q, sign] : terms)
      for (int a = 0; a < 3; ++a) row -= sign * direction[a] * position_row(q, times[i], a);
    own.push_back(row);
    own_values.push_back(-value[i]);
  }
  rows.insert(rows.end(), own.begin(), own.end());
  values.insert(values.end(), own_values.begin(), own_values.end());
  return true;
}

solvers::Disjunction stacked(const std::vector<Eigen::RowVectorXd>& rows, const std::vector<double>& values,
                             int per_alternative) {
  solvers::Disjunction d;
  d.rows_per_alternative = per_alternative;
  d.rows.resize(static_cast<Eigen::Index>(rows.size()), rows.empty() ? 0 : rows.front().size());
  d.values.resize(static_cast<Eigen::Index>(rows.size()));
  for (size_t r = 0; r < rows.size(); ++r) d.rows.row(r) = rows[r], d.values[r] = values[r];
  return d;
}

// Points of a span that are not keyframes.
int free_points(const std::vector<double>& span, const Problem& problem) {
  const auto& keyframes = problem.vehicles[0].keyframes;
  return static_cast<int>(std::count_if(span.begin(), span.end(), [&](double t) {
    return t != keyframes.front().time && t != keyframes.back().time;
  }));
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
  auto position_row = [&](size_t q, double t, int a) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(variables);
    row.segment((3 * static_cast<int>(q) + a) * block, block) =
        testing::reference_row(times, n, 0, t, 0).cast<double>().transpose();
    return row;
  };
  std::vector<Eigen::RowVectorXd> inequalities;
  std::vector<double> inequality_values;
  for (size_t q = 0; q < vehicles && collision.overlap && !problem.obstacles.empty(); ++q) {
    const Eigen::Vector3d size(vehicle_model(problem.vehicles[q]).collision_box.data());
    for (int s = 0; s <= steps; ++s)
      for (int a = 0; a < 3; ++a) {
        const Eigen::RowVectorXd difference =
            position_row(q, T * s / (steps + 1), a) - position_row(q, T * (s + 1) / (steps + 1), a);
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
  // The times of each disjunction: every interior step (a face per step), or the two steps
  // of each interval and refine_points times between (a face per interval).
  std::vector<std::vector<double>> spans;
  const int refine = collision.refine_points;
  if (collision.per_interval) {
    for (int s = 0; s <= steps; ++s) {
      std::vector<double>& span = spans.emplace_back();
      for (int j = 0; j <= refine + 1; ++j) span.push_back(T * (s + j / (refine + 1.0)) / (steps + 1));
    }
  } else {
    for (int s = 1; s <= steps; ++s) spans.push_back({T * s / (steps + 1)});
  }
  for (size_t q = 0; q < vehicles; ++q) {
    const Eigen::Vector3d size(vehicle_model(problem.vehicles[q]).collision_box.data());
    for (const Obstacle& obstacle : problem.obstacles)
      for (const std::vector<double>& span : spans) {
        std::vector<Eigen::RowVectorXd> rows;
        std::vector<double> values;
        for (int f = 0; f < obstacle.shape.faces(); ++f) {
          std::vector<double> offsets;
          for (double t : span) offsets.push_back(obstacle.at(t).inflated(size, collision.margin).offsets[f]);
          add_alternative(rows, values, obstacle.shape.normals.row(f).transpose(), offsets, span, {{q, 1.0}},
                          position_row, problem);
        }
        miqp.disjunctions.push_back(stacked(rows, values, free_points(span, problem)));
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
      for (const std::vector<double>& span : spans) {
        std::vector<Eigen::RowVectorXd> rows;
        std::vector<double> values;
        for (const auto& [direction, distance] : sides)
          add_alternative(rows, values, direction, std::vector<double>(span.size(), distance), span,
                          {{a, 1.0}, {b, -1.0}}, position_row, problem);
        miqp.disjunctions.push_back(stacked(rows, values, free_points(span, problem)));
      }
    }
  return miqp;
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
