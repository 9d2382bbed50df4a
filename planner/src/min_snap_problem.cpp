#include "snapplan/planner/min_snap_problem.h"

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

MinSnapProblem::MinSnapProblem(std::shared_ptr<const LegendreBasis> basis,
                               std::vector<double> durations, FixedPattern pattern)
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
      auto start_row = [&](bool is_fixed) {
        rows.startVec(constraint_count());
        rows_.push_back({i, order, is_fixed});
        return constraint_count() - 1;
      };
      if (fixed) {
        if (has_left) add_entries(i - 1, true, order, 1.0, start_row(true));
        if (has_right) add_entries(i, false, order, 1.0, start_row(true));
      } else if (has_left && has_right && order <= k) {
        const int row = start_row(false);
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

}  // namespace snapplan::planner
