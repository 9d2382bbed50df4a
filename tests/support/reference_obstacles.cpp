#include "reference_obstacles.h"

#include "reference_min_snap.h"
#include "snapplan/planner/model/vehicle_model.h"
#include "snapplan/solvers/dual_active_set_qp.h"

#include <cmath>

namespace snapplan::testing {

using namespace planner;

ReferenceMiqp reference_obstacle_miqp(const Problem& problem) {
  const Vehicle& vehicle = problem.vehicles[0];
  const int n = problem.basis.coefficients, k = problem.basis.minimize_derivative;
  std::vector<double> times;
  for (const Keyframe& keyframe : vehicle.keyframes) times.push_back(keyframe.time);
  const int block = n * (static_cast<int>(times.size()) - 1), variables = 3 * block;
  solvers::DenseQp qp;
  qp.hessian = Eigen::MatrixXd::Zero(variables, variables);
  qp.linear_cost = Eigen::VectorXd::Zero(variables);
  std::vector<Eigen::RowVectorXd> equalities;
  std::vector<double> equality_values;
  for (int a = 0; a < 3; ++a) {
    std::vector<FixedValues> fixed;
    for (const Keyframe& keyframe : vehicle.keyframes) fixed.push_back(keyframe.fixed[a]);
    const testing::ReferenceQp axis = testing::reference_qp(times, fixed, n, k);
    qp.hessian.block(a * block, a * block, block, block) = axis.hessian.cast<double>();
    for (size_t r = 0; r < axis.rows.size(); ++r) {
      Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(variables);
      row.segment(a * block, block) = axis.rows[r].cast<double>().transpose();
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
  const int steps = problem.collision.steps_per_segment;
  const double T = times[1] - times[0];
  auto position_row = [&](double t, int a) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(variables);
    row.segment(a * block, block) = testing::reference_row(times, n, 0, t, 0).cast<double>().transpose();
    return row;
  };
  const Eigen::Vector3d size(vehicle_model(vehicle).collision_box.data());
  std::vector<Eigen::RowVectorXd> inequalities;
  std::vector<double> inequality_values;
  for (int s = 0; s <= steps && problem.collision.overlap; ++s)
    for (int a = 0; a < 3; ++a) {
      const Eigen::RowVectorXd difference =
          position_row(T * s / (steps + 1), a) - position_row(T * (s + 1) / (steps + 1), a);
      inequalities.push_back(difference);
      inequalities.push_back(-difference);
      inequality_values.push_back(size[a]);
      inequality_values.push_back(size[a]);
    }
  ReferenceMiqp miqp;
  miqp.qp = qp;
  miqp.qp.inequality_matrix.resize(static_cast<Eigen::Index>(inequalities.size()), variables);
  miqp.qp.inequality_values.resize(static_cast<Eigen::Index>(inequalities.size()));
  for (size_t r = 0; r < inequalities.size(); ++r) {
    miqp.qp.inequality_matrix.row(r) = inequalities[r];
    miqp.qp.inequality_values[r] = inequality_values[r];
  }
  // Faces: per (obstacle, interior step), "outside face f" as a row and a value.
  for (const Obstacle& obstacle : problem.obstacles)
    for (int s = 1; s <= steps; ++s) {
      const double t = T * s / (steps + 1);
      const geometry::ConvexPolytope grown = obstacle.at(t).inflated(size, problem.collision.margin);
      solvers::Disjunction faces;
      faces.rows = Eigen::MatrixXd::Zero(grown.faces(), variables);
      faces.values.resize(grown.faces());
      for (int f = 0; f < grown.faces(); ++f) {
        for (int a = 0; a < 3; ++a) faces.rows.row(f) -= grown.normals(f, a) * position_row(t, a);
        faces.values[f] = -grown.offsets[f];
      }
      miqp.disjunctions.push_back(std::move(faces));
    }
  return miqp;
}

double enumerate_assignments(const ReferenceMiqp& miqp) {
  const auto& disjunctions = miqp.disjunctions;
  std::vector<int> choice(disjunctions.size(), 0);
  double best = INFINITY;
  const Eigen::Index base = miqp.qp.inequality_matrix.rows();
  for (;;) {
    solvers::DenseQp node = miqp.qp;
    node.inequality_matrix.conservativeResize(base + static_cast<Eigen::Index>(disjunctions.size()),
                                              Eigen::NoChange);
    node.inequality_values.conservativeResize(base + static_cast<Eigen::Index>(disjunctions.size()));
    for (size_t d = 0; d < disjunctions.size(); ++d) {
      node.inequality_matrix.row(base + d) = disjunctions[d].rows.row(choice[d]);
      node.inequality_values[base + d] = disjunctions[d].values[choice[d]];
    }
    const solvers::QpResult result = solvers::DualActiveSetQp().solve(node);
    if (result.optimal()) best = std::min(best, result.objective);
    size_t d = 0;
    while (d < disjunctions.size() && ++choice[d] == disjunctions[d].alternatives()) choice[d++] = 0;
    if (d == disjunctions.size()) return best;
  }
}

}  // namespace snapplan::testing
