#include "snapplan/planner/formulation/min_snap_problem.h"

#include <algorithm>
#include <stdexcept>

namespace snapplan::planner {

FixedPattern fixed_pattern(const std::vector<Keyframe>& keyframes, int axis) {
  FixedPattern pattern(keyframes.size(), 0u);
  for (size_t i = 0; i < keyframes.size(); ++i)
    for (int order = 0; order <= kMaxFixedOrder; ++order)
      if (keyframes[i].fixed[axis][order]) pattern[i] |= 1u << order;
  return pattern;
}

std::vector<std::vector<int>> position_axes_by_pattern(const std::vector<Keyframe>& keyframes) {
  std::vector<std::vector<int>> groups;
  std::vector<FixedPattern> patterns;
  for (int axis = 0; axis < 3; ++axis) {
    const FixedPattern pattern = fixed_pattern(keyframes, axis);
    size_t g = 0;
    while (g < groups.size() && patterns[g] != pattern) ++g;
    if (g == groups.size()) {
      groups.emplace_back();
      patterns.push_back(pattern);
    }
    groups[g].push_back(axis);
  }
  return groups;
}

MinSnapProblem::MinSnapProblem(std::shared_ptr<const LegendreBasis> basis, std::vector<double> durations,
                               FixedPattern pattern)
    : basis_(std::move(basis)), durations_(std::move(durations)), pattern_(std::move(pattern)) {
  const int m = segment_count();
  const int n = basis_->coefficients();
  const int k = basis_->minimized_derivative();
  if (m < 1 || static_cast<int>(pattern_.size()) != m + 1)
    throw std::invalid_argument("MinSnapProblem: need m >= 1 segments and m+1 pattern entries");

  // Rows are generated in order and, within a row, segments (hence columns) increase, so
  // the matrix is filled row by row in compressed form and converted once.
  Eigen::SparseMatrix<double, Eigen::RowMajor, int> rows(2 * (k + 2) * (m + 1), variable_count());
  rows.reserve(2 * (k + 2) * (m + 1) * n);
  auto add_entries = [&](int segment, bool at_end, int order, double sign, int row) {
    double values[32];
    basis_->evaluate_at_boundary(at_end, durations_[segment], order, values);
    for (int i = 0; i < n; ++i)
      if (values[i] != 0.0) rows.insertBack(row, segment * n + i) = sign * values[i];
  };
  const int highest_order = std::max(k, kMaxFixedOrder);
  for (int i = 0; i <= m; ++i) {
    for (int order = 0; order <= highest_order; ++order) {
      const bool fixed = order <= kMaxFixedOrder && (pattern_[i] >> order & 1u);
      const bool has_left = i > 0, has_right = i < m;
      auto start_row = [&](bool is_fixed, int left, int right, double right_sign) {
        rows.startVec(constraint_count());
        rows_.push_back({i, order, is_fixed, left, right, right_sign});
        return constraint_count() - 1;
      };
      if (fixed) {
        if (has_left) add_entries(i - 1, true, order, 1.0, start_row(true, i - 1, -1, 1.0));
        if (has_right) add_entries(i, false, order, 1.0, start_row(true, -1, i, 1.0));
      } else if (has_left && has_right && order <= k) {
        const int row = start_row(false, i - 1, i, -1.0);
        add_entries(i - 1, true, order, 1.0, row);
        add_entries(i, false, order, -1.0, row);
      }
    }
  }
  rows.finalize();
  rows.conservativeResize(constraint_count(), variable_count());
  constraints_ = rows;
  constraints_.makeCompressed();

  hessian_.resize(variable_count(), variable_count());
  hessian_.reserve(variable_count());
  for (int w = 0; w < m; ++w) {
    const Eigen::VectorXd weights = basis_->cost_weights(durations_[w]);
    for (int i = 0; i < n; ++i) {
      const int index = w * n + i;
      hessian_.startVec(index);
      if (weights[i] != 0.0) hessian_.insertBack(index, index) = 2.0 * weights[i];
    }
  }
  hessian_.finalize();
}

Eigen::VectorXd MinSnapProblem::constraint_values(const std::vector<FixedValues>& fixed) const {
  if (fixed.size() != pattern_.size())
    throw std::invalid_argument("MinSnapProblem::constraint_values: one entry per keyframe");
  Eigen::VectorXd b = Eigen::VectorXd::Zero(constraint_count());
  for (int r = 0; r < constraint_count(); ++r) {
    const Row& row = rows_[r];
    if (!row.fixed) continue;
    const auto& value = fixed[row.keyframe][row.order];
    if (!value) throw std::invalid_argument("MinSnapProblem::constraint_values: pattern mismatch");
    b[r] = *value;
  }
  return b;
}

Eigen::VectorXd MinSnapProblem::duration_gradient(const Eigen::VectorXd& solution,
                                                  const Eigen::VectorXd& multipliers) const {
  const int n = basis_->coefficients();
  const int k = basis_->minimized_derivative();
  if (solution.size() != variable_count() || multipliers.size() != constraint_count())
    throw std::invalid_argument("MinSnapProblem::duration_gradient: wrong sizes");
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(segment_count());
  // ½ xᵀ (∂H/∂T_w) x: the cost weights T/(2p+1) give Σ_p c_p²/(2p+1).
  for (int w = 0; w < segment_count(); ++w)
    for (int p = 0; p < n - k; ++p)
      gradient[w] += solution[w * n + p] * solution[w * n + p] / (2.0 * p + 1.0);
  // λᵀ (∂A/∂T_w) x, row by row.
  double values[32];
  auto add = [&](int segment, bool at_end, int order, double weight) {
    basis_->boundary_duration_derivative(at_end, durations_[segment], order, values);
    double dot = 0.0;
    for (int i = 0; i < n; ++i) dot += values[i] * solution[segment * n + i];
    gradient[segment] += weight * dot;
  };
  for (int r = 0; r < constraint_count(); ++r) {
    const Row& row = rows_[r];
    if (row.left_segment >= 0) add(row.left_segment, true, row.order, multipliers[r]);
    if (row.right_segment >= 0) add(row.right_segment, false, row.order, row.right_sign * multipliers[r]);
  }
  return gradient;
}

}  // namespace snapplan::planner
