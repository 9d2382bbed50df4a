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

  std::vector<Eigen::Triplet<double, int>> entries;
  auto add_row = [&](int segment, double local_time, int order, double sign, int row) {
    double values[32];
    basis_->evaluate(local_time, durations_[segment], order, values);
    for (int i = 0; i < n; ++i)
      if (values[i] != 0.0) entries.emplace_back(row, segment * n + i, sign * values[i]);
  };
  const int highest_order = std::max(k, kMaxFixedOrder);
  for (int i = 0; i <= m; ++i) {
    for (int order = 0; order <= highest_order; ++order) {
      const bool fixed = order <= kMaxFixedOrder && (pattern_[i] >> order & 1u);
      const bool has_left = i > 0, has_right = i < m;
      if (fixed) {
        if (has_left) {
          add_row(i - 1, durations_[i - 1], order, 1.0, constraint_count());
          rows_.push_back({i, order, true});
        }
        if (has_right) {
          add_row(i, 0.0, order, 1.0, constraint_count());
          rows_.push_back({i, order, true});
        }
      } else if (has_left && has_right && order <= k) {
        const int row = constraint_count();
        add_row(i - 1, durations_[i - 1], order, 1.0, row);
        add_row(i, 0.0, order, -1.0, row);
        rows_.push_back({i, order, false});
      }
    }
  }
  constraints_.resize(constraint_count(), variable_count());
  constraints_.setFromTriplets(entries.begin(), entries.end());
  constraints_.makeCompressed();

  hessian_.resize(variable_count(), variable_count());
  std::vector<Eigen::Triplet<double, int>> diagonal;
  for (int w = 0; w < m; ++w) {
    const Eigen::VectorXd weights = basis_->cost_weights(durations_[w]);
    for (int i = 0; i < n; ++i)
      if (weights[i] != 0.0) diagonal.emplace_back(w * n + i, w * n + i, 2.0 * weights[i]);
  }
  hessian_.setFromTriplets(diagonal.begin(), diagonal.end());
  hessian_.makeCompressed();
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
