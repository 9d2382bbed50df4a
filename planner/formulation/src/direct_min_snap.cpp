#include "snapplan/planner/formulation/direct_min_snap.h"

#include <algorithm>
#include <chrono>

namespace snapplan::planner {

// Variables are segment-major and constraints join neighbouring segments: a chain, so the
// banded order gives the sparse solve a banded factor.
namespace {

// c when every value a column fixes is c at order 0 and 0 at the orders above; nullopt
// otherwise (or when it fixes no position).
std::optional<double> constant_value(const FixedPattern& pattern, const std::vector<FixedValues>& values) {
  std::optional<double> constant;
  for (size_t i = 0; i < pattern.size(); ++i)
    for (int order = 0; order <= kMaxFixedOrder; ++order) {
      if (!(pattern[i] >> order & 1u)) continue;
      if (!values[i][order]) return std::nullopt;
      const double value = *values[i][order];
      if (order > 0 ? value != 0.0 : constant && value != *constant) return std::nullopt;
      if (order == 0) constant = value;
    }
  return constant;
}

}  // namespace

DirectMinSnapSolver::DirectMinSnapSolver() : sparse_({.ordering = solvers::KktOrdering::kBanded}) {}

bool DirectMinSnapSolver::solve(const std::shared_ptr<const LegendreBasis>& basis,
                                const std::vector<double>& durations, const FixedPattern& pattern,
                                const std::vector<const std::vector<FixedValues>*>& fixed, double* build_s) {
  basis_ = basis;
  durations_ = durations;
  used_chain_ = constant_ = false;
  if (MinSnapChain::applies(*basis, pattern) && solve_constant(*basis, pattern, fixed)) return true;
  used_chain_ = MinSnapChain::applies(*basis, pattern) &&
                chain_.solve(*basis, durations, pattern, fixed, coefficients_);
  if (used_chain_) {
    conditions_ = chain_.conditions();
    refinement_steps_ = 0;
    residual_ = chain_.residual();
    message_.clear();
    return true;
  }
  const auto start = std::chrono::steady_clock::now();
  problem_.emplace(basis, durations, pattern);
  if (build_s) *build_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int columns = static_cast<int>(fixed.size());
  Eigen::MatrixXd values(problem_->constraint_count(), columns);
  for (int c = 0; c < columns; ++c) values.col(c) = problem_->constraint_values(*fixed[c]);
  const solvers::EqualityQpResult result =
      sparse_.solve(problem_->hessian(), problem_->constraint_matrix(),
                    Eigen::MatrixXd::Zero(problem_->variable_count(), columns), values);
  conditions_ = problem_->constraint_count();
  refinement_steps_ = result.refinement_steps;
  residual_ = std::max(result.stationarity_residual, result.feasibility_residual);
  if (!result.optimal()) {
    message_ = result.brief();
    return false;
  }
  coefficients_ = result.primal;
  multipliers_ = result.multipliers;
  message_.clear();
  return true;
}

bool DirectMinSnapSolver::solve_constant(const LegendreBasis& basis, const FixedPattern& pattern,
                                         const std::vector<const std::vector<FixedValues>*>& fixed) {
  const int n = basis.coefficients(), k = basis.minimized_derivative();
  const int segments = static_cast<int>(durations_.size());
  std::vector<double> constants;
  for (const auto* column : fixed) {
    const std::optional<double> constant = constant_value(pattern, *column);
    if (!constant) return false;
    constants.push_back(*constant);
  }
  coefficients_.setZero(static_cast<Eigen::Index>(segments) * n, static_cast<Eigen::Index>(fixed.size()));
  for (size_t c = 0; c < constants.size(); ++c)
    for (int w = 0; w < segments; ++w)
      coefficients_(w * n + n - k, static_cast<Eigen::Index>(c)) = constants[c];
  constant_ = true;
  conditions_ = MinSnapChain::condition_count(pattern, k);
  refinement_steps_ = 0;
  residual_ = 0.0;
  message_.clear();
  return true;
}

double DirectMinSnapSolver::cost(int column) const {
  const int n = basis_->coefficients();
  double total = 0.0;
  for (size_t w = 0; w < durations_.size(); ++w) {
    const Eigen::VectorXd weights = basis_->cost_weights(durations_[w]);
    const auto x = coefficients_.col(column).segment(static_cast<Eigen::Index>(w) * n, n);
    total += x.dot(weights.cwiseProduct(x));
  }
  return total;
}

Eigen::VectorXd DirectMinSnapSolver::duration_gradient(int column) const {
  if (constant_) return Eigen::VectorXd::Zero(static_cast<Eigen::Index>(durations_.size()));
  if (used_chain_) return chain_.duration_gradient(column);
  return problem_->duration_gradient(coefficients_.col(column), multipliers_.col(column));
}

}  // namespace snapplan::planner
