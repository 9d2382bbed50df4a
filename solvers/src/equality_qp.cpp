#include "snapplan/solvers/equality_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

extern "C" {  // ldl.h lacks extern "C" (DEPENDENCIES.md)
#include <amd.h>
#include <ldl.h>
}

namespace snapplan::solvers {

std::string_view to_string(EqualityQpStatus status) {
  switch (status) {
    case EqualityQpStatus::kNotRun: return "not_run";
    case EqualityQpStatus::kOptimal: return "optimal";
    case EqualityQpStatus::kSingular: return "singular";
    case EqualityQpStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

bool EqualityQpOptions::valid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(primal_regularization > 0.0) || !std::isfinite(primal_regularization))
    return fail("primal_regularization must be positive and finite");
  if (!(dual_regularization > 0.0) || !std::isfinite(dual_regularization))
    return fail("dual_regularization must be positive and finite");
  if (max_refinement_steps < 1) return fail("max_refinement_steps must be at least 1");
  if (!(tolerance > 0.0) || !(acceptable_tolerance >= tolerance))
    return fail("need 0 < tolerance <= acceptable_tolerance");
  return true;
}

std::string EqualityQpResult::brief() const {
  std::ostringstream out;
  out << to_string(status) << ": " << message << " (stationarity " << stationarity_residual
      << ", feasibility " << feasibility_residual << ", refinement steps " << refinement_steps
      << ", nnz(L) " << factor_nonzeros << ")";
  return out.str();
}

EqualityQpSolver::EqualityQpSolver(EqualityQpOptions options) : options_(options) {
  std::string why;
  if (!options_.valid(&why)) throw std::invalid_argument("EqualityQpOptions: " + why);
}

namespace {

// K_reg with both triangles stored, as AMD and LDL (with a permutation) expect.
SparseMatrix regularised_kkt(const SparseMatrix& hessian, const SparseMatrix& constraints,
                             double delta, double epsilon) {
  const int n = static_cast<int>(hessian.rows());
  const int m = static_cast<int>(constraints.rows());
  std::vector<Eigen::Triplet<double, int>> entries;
  entries.reserve(static_cast<size_t>(hessian.nonZeros() + 2 * constraints.nonZeros() + n + m));
  for (int col = 0; col < n; ++col) {
    for (SparseMatrix::InnerIterator it(hessian, col); it; ++it)
      entries.emplace_back(static_cast<int>(it.row()), col, it.value());
    entries.emplace_back(col, col, delta);
  }
  for (int col = 0; col < n; ++col) {
    for (SparseMatrix::InnerIterator it(constraints, col); it; ++it) {
      const int row = n + static_cast<int>(it.row());
      entries.emplace_back(row, col, it.value());
      entries.emplace_back(col, row, it.value());
    }
  }
  for (int row = 0; row < m; ++row) entries.emplace_back(n + row, n + row, -epsilon);
  SparseMatrix kkt(n + m, n + m);
  kkt.setFromTriplets(entries.begin(), entries.end());
  kkt.makeCompressed();
  return kkt;
}

double max_abs(const Eigen::VectorXd& v) { return v.size() == 0 ? 0.0 : v.lpNorm<Eigen::Infinity>(); }

double infinity_norm(const SparseMatrix& matrix) {  // max row sum of |a_ij|
  Eigen::VectorXd row_sums = Eigen::VectorXd::Zero(matrix.rows());
  for (int col = 0; col < matrix.outerSize(); ++col)
    for (SparseMatrix::InnerIterator it(matrix, col); it; ++it)
      row_sums[it.row()] += std::abs(it.value());
  return max_abs(row_sums);
}

}  // namespace

void EqualityQpSolver::analyse(const SparseMatrix& kkt) {
  const int size = static_cast<int>(kkt.rows());
  Analysis& a = analysis_;
  a.column_starts.assign(kkt.outerIndexPtr(), kkt.outerIndexPtr() + size + 1);
  a.row_indices.assign(kkt.innerIndexPtr(), kkt.innerIndexPtr() + kkt.nonZeros());
  a.permutation.resize(size);
  a.inverse_permutation.resize(size);
  const int amd_status = amd_order(size, a.column_starts.data(), a.row_indices.data(),
                                   a.permutation.data(), nullptr, nullptr);
  if (amd_status != AMD_OK) throw std::runtime_error("AMD ordering failed");
  a.factor_column_starts.resize(size + 1);
  a.elimination_parent.resize(size);
  a.factor_column_counts.resize(size);
  std::vector<int> flag(size);
  ldl_symbolic(size, a.column_starts.data(), a.row_indices.data(), a.factor_column_starts.data(),
               a.elimination_parent.data(), a.factor_column_counts.data(), flag.data(),
               a.permutation.data(), a.inverse_permutation.data());
  analysed_ = true;
}

EqualityQpResult EqualityQpSolver::solve(const SparseMatrix& hessian,
                                         const SparseMatrix& constraint_matrix,
                                         const Eigen::MatrixXd& linear_costs,
                                         const Eigen::MatrixXd& constraint_values) {
  const int n = static_cast<int>(hessian.rows());
  const int m = static_cast<int>(constraint_matrix.rows());
  if (hessian.cols() != n || constraint_matrix.cols() != n || linear_costs.rows() != n ||
      constraint_values.rows() != m || linear_costs.cols() != constraint_values.cols())
    throw std::invalid_argument("EqualityQpSolver::solve: inconsistent dimensions");
  const int rhs_count = static_cast<int>(linear_costs.cols());
  const int size = n + m;

  EqualityQpResult result;
  result.primal.setZero(n, rhs_count);
  result.multipliers.setZero(m, rhs_count);

  SparseMatrix kkt = regularised_kkt(hessian, constraint_matrix, options_.primal_regularization,
                                     options_.dual_regularization);
  const bool same_pattern =
      analysed_ && static_cast<int>(analysis_.column_starts.size()) == size + 1 &&
      std::equal(analysis_.column_starts.begin(), analysis_.column_starts.end(),
                 kkt.outerIndexPtr()) &&
      static_cast<long>(analysis_.row_indices.size()) == kkt.nonZeros() &&
      std::equal(analysis_.row_indices.begin(), analysis_.row_indices.end(),
                 kkt.innerIndexPtr());
  if (!same_pattern) analyse(kkt);
  result.reused_analysis = same_pattern;

  Analysis& a = analysis_;
  const int factor_nonzeros = a.factor_column_starts[size];
  result.factor_nonzeros = factor_nonzeros;
  std::vector<int> factor_rows(factor_nonzeros), pattern(size), flag(size);
  std::vector<double> factor_values(factor_nonzeros), diagonal(size), work(size);
  const int pivots = ldl_numeric(
      size, a.column_starts.data(), a.row_indices.data(), kkt.valuePtr(),
      a.factor_column_starts.data(), a.elimination_parent.data(), a.factor_column_counts.data(),
      factor_rows.data(), factor_values.data(), diagonal.data(), work.data(), pattern.data(),
      flag.data(), a.permutation.data(), a.inverse_permutation.data());
  if (pivots != size) {
    result.status = EqualityQpStatus::kNumericalFailure;
    result.message = "zero pivot in LDL factorisation at column " + std::to_string(pivots);
    return result;
  }

  std::vector<double> permuted(size);
  auto solve_regularised = [&](Eigen::VectorXd& v) {
    ldl_perm(size, permuted.data(), v.data(), a.permutation.data());
    ldl_lsolve(size, permuted.data(), a.factor_column_starts.data(), factor_rows.data(),
               factor_values.data());
    ldl_dsolve(size, permuted.data(), diagonal.data());
    ldl_ltsolve(size, permuted.data(), a.factor_column_starts.data(), factor_rows.data(),
                factor_values.data());
    ldl_permt(size, v.data(), permuted.data(), a.permutation.data());
  };

  const double hessian_norm = infinity_norm(hessian);
  const double constraint_norm = infinity_norm(constraint_matrix);
  bool all_converged = true;
  double worst_scaled_residual = 0.0;
  for (int column = 0; column < rhs_count; ++column) {
    Eigen::VectorXd rhs(size);
    rhs << -linear_costs.col(column), constraint_values.col(column);
    Eigen::VectorXd solution = rhs;
    solve_regularised(solution);
    Eigen::VectorXd residual(size);
    double scaled = 0.0;
    double previous = std::numeric_limits<double>::infinity();
    int steps = 0;
    for (;; ++steps) {
      const auto x = solution.head(n);
      const auto lambda = solution.tail(m);
      residual.head(n) = rhs.head(n) - hessian * x - constraint_matrix.transpose() * lambda;
      residual.tail(m) = rhs.tail(m) - constraint_matrix * x;
      // Backward errors of each block, relative to the terms that make it up.
      const double x_norm = max_abs(x);
      const double stationarity_scale =
          1.0 + max_abs(rhs.head(n)) + hessian_norm * x_norm + constraint_norm * max_abs(lambda);
      const double feasibility_scale = 1.0 + max_abs(rhs.tail(m)) + constraint_norm * x_norm;
      scaled = std::max(max_abs(residual.head(n)) / stationarity_scale,
                        max_abs(residual.tail(m)) / feasibility_scale);
      if (!std::isfinite(scaled)) break;
      if (scaled <= options_.tolerance || steps >= options_.max_refinement_steps) break;
      if (scaled > 0.5 * previous) break;  // stagnation: K is singular or rounding floor
      previous = scaled;
      Eigen::VectorXd correction = residual;
      solve_regularised(correction);
      solution += correction;
    }
    result.refinement_steps = std::max(result.refinement_steps, steps);
    result.primal.col(column) = solution.head(n);
    result.multipliers.col(column) = solution.tail(m);
    result.stationarity_residual = std::max(result.stationarity_residual, max_abs(residual.head(n)));
    result.feasibility_residual = std::max(result.feasibility_residual, max_abs(residual.tail(m)));
    if (!std::isfinite(scaled)) {
      result.status = EqualityQpStatus::kNumericalFailure;
      result.message = "non-finite values during refinement";
      return result;
    }
    worst_scaled_residual = std::max(worst_scaled_residual, scaled);
    if (scaled > options_.acceptable_tolerance) all_converged = false;
  }
  std::ostringstream message;
  message << "scaled KKT residual " << worst_scaled_residual;
  if (all_converged) {
    result.status = EqualityQpStatus::kOptimal;
  } else {
    result.status = EqualityQpStatus::kSingular;
    message << " did not fall below " << options_.acceptable_tolerance
            << ": the constraints are contradictory or the KKT matrix is singular";
  }
  result.message = message.str();
  return result;
}

}  // namespace snapplan::solvers
