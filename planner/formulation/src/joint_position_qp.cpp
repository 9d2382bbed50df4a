#include "snapplan/planner/formulation/joint_position_qp.h"

#include "snapplan/planner/formulation/inequality_constraints.h"

#include <sstream>

namespace snapplan::planner {

JointPositionQp::JointPositionQp(const Vehicle& vehicle, size_t index, const Basis& basis,
                                 const NondimensionalFrame& frame)
    : legendre_(LegendreBasis::get(basis.coefficients, basis.minimize_derivative)), frame_(frame) {
  const auto& keyframes = vehicle.keyframes;
  for (const Keyframe& keyframe : keyframes) knots_.push_back(keyframe.time);
  const auto& legendre = legendre_;
  const int n = basis.coefficients;
  const int m = static_cast<int>(frame.durations.size());
  block_ = m * n;
  // Built sparse: the dense form of a long problem would not fit.
  std::vector<Eigen::Triplet<double, int>> hessian_entries, equality_entries, inequality_entries;
  Eigen::VectorXd equality_values(0);
  int equalities = 0;
  for (int a = 0; a < 3; ++a) {
    axes_.emplace_back(legendre, frame.durations, fixed_pattern(keyframes, a));
    const MinSnapProblem& axis = axes_.back();
    for (int col = 0; col < axis.hessian().outerSize(); ++col)
      for (solvers::SparseMatrix::InnerIterator it(axis.hessian(), col); it; ++it)
        hessian_entries.emplace_back(a * block_ + static_cast<int>(it.row()), a * block_ + col, it.value());
    for (int col = 0; col < axis.constraint_matrix().outerSize(); ++col)
      for (solvers::SparseMatrix::InnerIterator it(axis.constraint_matrix(), col); it; ++it)
        equality_entries.emplace_back(equalities + static_cast<int>(it.row()), a * block_ + col, it.value());
    equality_values.conservativeResize(equalities + axis.constraint_count());
    equality_values.tail(axis.constraint_count()) = axis.constraint_values(frame.fixed_values(keyframes, a));
    equalities += axis.constraint_count();
  }
  std::vector<double> values;
  for (const PointConstraint& family : point_constraints(vehicle, index)) {
    const int w = family.segment;
    for (double t : constraint_sample_times(keyframes[w].time, keyframes[w + 1].time, family.samples)) {
      const int row = static_cast<int>(values.size());
      const Row sample = point_row(w, t, family.derivative, family.weights, family.bound);
      for (const auto& [column, value] : sample.entries) inequality_entries.emplace_back(row, column, value);
      const double bound = sample.bound;
      std::ostringstream description;
      description << family.source << " (" << family.side << ") at t = " << t << " s";
      descriptions_.push_back(description.str());
      rows_.push_back({w, family.derivative});
      values.push_back(bound);
    }
  }
  qp_.hessian.resize(3 * block_, 3 * block_);
  qp_.hessian.setFromTriplets(hessian_entries.begin(), hessian_entries.end());
  qp_.linear_cost = Eigen::VectorXd::Zero(3 * block_);
  qp_.equality_matrix.resize(equalities, 3 * block_);
  qp_.equality_matrix.setFromTriplets(equality_entries.begin(), equality_entries.end());
  qp_.equality_values = equality_values;
  qp_.inequality_matrix.resize(static_cast<int>(values.size()), 3 * block_);
  qp_.inequality_matrix.setFromTriplets(inequality_entries.begin(), inequality_entries.end());
  qp_.inequality_values =
      Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

JointPositionQp::Row JointPositionQp::point_row(int segment, double time, int derivative,
                                                const std::array<double, 3>& weights, double bound) const {
  const int n = legendre_->coefficients();
  const double local = (time - knots_[segment]) / frame_.time_unit;
  const Eigen::RowVectorXd basis_row = legendre_->row(local, frame_.durations[segment], derivative);
  Row row;
  row.bound = bound;
  for (int a = 0; a < 3; ++a) {
    if (weights[a] == 0.0) continue;
    const AxisScaling& scaling = frame_.axes[a];
    const double factor = weights[a] * scaling.scale * integer_power(frame_.time_unit, -derivative);
    for (int i = 0; i < n; ++i)
      if (basis_row[i] != 0.0) row.entries.emplace_back(a * block_ + segment * n + i, factor * basis_row[i]);
    if (derivative == 0) row.bound -= weights[a] * scaling.shift;
  }
  return row;
}

JointPositionQp::PositionRow JointPositionQp::position_row(int segment, double time) const {
  const int n = legendre_->coefficients();
  PositionRow row;
  row.basis = legendre_->row((time - knots_[segment]) / frame_.time_unit, frame_.durations[segment], 0);
  for (int a = 0; a < 3; ++a) {
    row.first[a] = a * block_ + segment * n;
    row.scale[a] = frame_.axes[a].scale;
    row.shift[a] = frame_.axes[a].shift;
  }
  return row;
}

Eigen::Vector3d JointPositionQp::PositionRow::at(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Eigen::Vector3d p;
  for (int a = 0; a < 3; ++a) p[a] = scale[a] * basis.dot(x.segment(first[a], basis.size())) + shift[a];
  return p;
}

double JointPositionQp::PositionRow::add_to(Eigen::Ref<Eigen::RowVectorXd> row, int offset,
                                            const Eigen::Vector3d& direction, double weight) const {
  double constant = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (direction[a] == 0.0) continue;
    row.segment(offset + first[a], basis.size()) += weight * direction[a] * scale[a] * basis;
    constant += weight * direction[a] * shift[a];
  }
  return constant;
}

Eigen::RowVectorXd JointPositionQp::Row::dense(int variables) const {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(variables);
  for (const auto& [column, value] : entries) row[column] += value;
  return row;
}

bool JointPositionQp::uses_ipopt(QpBackend backend) const {
  return backend == QpBackend::kIpopt || (backend == QpBackend::kAuto && 3 * block_ > kDenseVariableLimit);
}

solvers::QpResult JointPositionQp::solve(QpBackend backend, const std::vector<int>& active_set_guess) const {
  if (uses_ipopt(backend)) return solvers::solve_with_ipopt(qp_);
  return solvers::DualActiveSetQp().solve(qp_.dense(), active_set_guess);
}

double JointPositionQp::nondimensional_cost(const Eigen::VectorXd& primal) const {
  return 0.5 * primal.dot(qp_.hessian * primal);
}

Eigen::VectorXd JointPositionQp::duration_gradient(const solvers::QpResult& optimum) const {
  const Eigen::VectorXd& x = optimum.primal;
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(axes_.front().segment_count()));
  int equality = 0;
  for (int a = 0; a < 3; ++a) {
    const MinSnapProblem& axis = axes_[a];
    gradient += axis.duration_gradient(x.segment(a * block_, block_), optimum.equality_multipliers.segment(
                                                                          equality, axis.constraint_count()));
    equality += axis.constraint_count();
  }
  const LegendreBasis& basis = axes_.front().basis();
  const int n = basis.coefficients();
  const std::vector<double>& durations = axes_.front().durations();
  const solvers::SparseMatrix& rows = qp_.inequality_matrix;
  for (int col = 0; col < rows.outerSize(); ++col)
    for (solvers::SparseMatrix::InnerIterator it(rows, col); it; ++it) {
      const double multiplier = optimum.inequality_multipliers[it.row()];
      if (multiplier == 0.0) continue;
      const SampleRow& row = rows_[it.row()];
      const int power = basis.duration_power(col % n) - row.derivative;
      gradient[row.segment] += multiplier * it.value() * x[col] * power / durations[row.segment];
    }
  return gradient;
}

}  // namespace snapplan::planner
