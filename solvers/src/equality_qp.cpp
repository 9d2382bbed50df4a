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
      << ", eliminated " << eliminated_variables << ", nnz(L) " << factor_nonzeros << ")";
  return out.str();
}

EqualityQpSolver::EqualityQpSolver(EqualityQpOptions options) : options_(options) {
  std::string why;
  if (!options_.valid(&why)) throw std::invalid_argument("EqualityQpOptions: " + why);
}

namespace {

double max_abs(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return v.size() == 0 ? 0.0 : v.lpNorm<Eigen::Infinity>();
}

double infinity_norm(const SparseMatrix& matrix) {  // max row sum of |a_ij|
  Eigen::VectorXd row_sums = Eigen::VectorXd::Zero(matrix.rows());
  for (int col = 0; col < matrix.outerSize(); ++col)
    for (SparseMatrix::InnerIterator it(matrix, col); it; ++it) row_sums[it.row()] += std::abs(it.value());
  return max_abs(row_sums);
}

// Banded order of the reduced system: kept variables in their original order, each
// constraint right before the last original variable it involves. A variable without cost
// (zero diagonal) then comes after a constraint that pins it, so its pivot is well away
// from zero and the regularisation barely perturbs the first solve.
std::vector<int> banded_order(const SparseMatrix& constraints, const std::vector<int>& reduced_index, int kept) {
  const int n = static_cast<int>(constraints.cols());
  const int m = static_cast<int>(constraints.rows());
  std::vector<int> anchor(m, -1);
  for (int col = 0; col < n; ++col)
    for (SparseMatrix::InnerIterator it(constraints, col); it; ++it) anchor[it.row()] = col;
  // Bucket the constraints by anchor + 1 (bucket 0: constraints without variables).
  std::vector<int> bucket_start(n + 2, 0);
  for (int r = 0; r < m; ++r) ++bucket_start[anchor[r] + 2];
  for (int i = 1; i < n + 2; ++i) bucket_start[i] += bucket_start[i - 1];
  std::vector<int> rows_by_anchor(m);
  std::vector<int> fill(bucket_start.begin(), bucket_start.end() - 1);
  for (int r = 0; r < m; ++r) rows_by_anchor[fill[anchor[r] + 1]++] = r;
  std::vector<int> order;
  order.reserve(kept + m);
  for (int i = bucket_start[0]; i < bucket_start[1]; ++i) order.push_back(kept + rows_by_anchor[i]);
  for (int col = 0; col < n; ++col) {
    for (int i = bucket_start[col + 1]; i < bucket_start[col + 2]; ++i) order.push_back(kept + rows_by_anchor[i]);
    if (reduced_index[col] >= 0) order.push_back(reduced_index[col]);
  }
  return order;
}

}  // namespace

void EqualityQpSolver::analyse(int size, std::vector<int> permutation) {
  Analysis& a = analysis_;
  a.inverse_permutation.resize(size);
  if (permutation.empty()) {
    permutation.resize(size);
    if (amd_order(size, a.column_starts.data(), a.row_indices.data(), permutation.data(), nullptr,
                  nullptr) != AMD_OK)
      throw std::runtime_error("AMD ordering failed");
  }
  a.permutation = std::move(permutation);
  a.factor_column_starts.resize(size + 1);
  a.elimination_parent.resize(size);
  a.factor_column_counts.resize(size);
  std::vector<int> flag(size);
  ldl_symbolic(size, a.column_starts.data(), a.row_indices.data(), a.factor_column_starts.data(),
               a.elimination_parent.data(), a.factor_column_counts.data(), flag.data(),
               a.permutation.data(), a.inverse_permutation.data());
  analysed_ = true;
}

namespace {

// Ruiz equilibration of K = [H Aᵀ; A 0]: diagonal scalings s (variables) and r (constraints)
// such that every row of diag(s, r) K diag(s, r) has ∞-norm close to 1. Without it, very
// unequal segment durations (ratios of 100 and more) spread the entries of K over many
// decades, and a fixed regularisation dominates the small ones.
void equilibrate(const SparseMatrix& hessian, const SparseMatrix& constraints, Eigen::VectorXd& s, Eigen::VectorXd& r) {
  const int n = static_cast<int>(hessian.rows());
  const int m = static_cast<int>(constraints.rows());
  s.setOnes(n);
  r.setOnes(m);
  Eigen::VectorXd column_norm(n), row_norm(m);
  for (int iteration = 0; iteration < 3; ++iteration) {  // 3 passes: ∞-norms within 2× of 1
    column_norm.setZero();
    row_norm.setZero();
    for (int col = 0; col < n; ++col) {
      for (SparseMatrix::InnerIterator it(hessian, col); it; ++it)
        column_norm[col] = std::max(column_norm[col], std::abs(it.value()) * s[it.row()] * s[col]);
      for (SparseMatrix::InnerIterator it(constraints, col); it; ++it) {
        const double value = std::abs(it.value()) * r[it.row()] * s[col];
        column_norm[col] = std::max(column_norm[col], value);
        row_norm[it.row()] = std::max(row_norm[it.row()], value);
      }
    }
    for (int j = 0; j < n; ++j)
      if (column_norm[j] > 0.0) s[j] /= std::sqrt(column_norm[j]);
    for (int i = 0; i < m; ++i)
      if (row_norm[i] > 0.0) r[i] /= std::sqrt(row_norm[i]);
  }
  // Powers of two: the scaled matrices are then exact, so refining against them is refining
  // against the problem given.
  for (int j = 0; j < n; ++j) s[j] = std::exp2(std::round(std::log2(s[j])));
  for (int i = 0; i < m; ++i) r[i] = std::exp2(std::round(std::log2(r[i])));
}

}  // namespace

EqualityQpResult EqualityQpSolver::solve(const SparseMatrix& hessian, const SparseMatrix& constraint_matrix,
                                         const Eigen::MatrixXd& linear_costs,
                                         const Eigen::MatrixXd& constraint_values) {
  const int n = static_cast<int>(hessian.rows());
  const int m = static_cast<int>(constraint_matrix.rows());
  if (hessian.cols() != n || constraint_matrix.cols() != n || linear_costs.rows() != n ||
      constraint_values.rows() != m || linear_costs.cols() != constraint_values.cols())
    throw std::invalid_argument("EqualityQpSolver::solve: inconsistent dimensions");
  // Solve the equilibrated problem (x = S x', λ = R λ') and report residuals of the original.
  Eigen::VectorXd& s = workspace_.variable_scale;
  Eigen::VectorXd& r = workspace_.constraint_scale;
  equilibrate(hessian, constraint_matrix, s, r);
  const SparseMatrix scaled_hessian = s.asDiagonal() * hessian * s.asDiagonal();
  const SparseMatrix scaled_constraints = r.asDiagonal() * constraint_matrix * s.asDiagonal();
  // Refinement converges when δ‖K⁻¹‖ < 1. On ill-conditioned problems (segments whose
  // durations differ by 100× and more) it may not at the default δ, ε: then factor again
  // with them 100 and 10⁴ times smaller (same analysis, numeric work only).
  const Eigen::MatrixXd scaled_costs = s.asDiagonal() * linear_costs;
  const Eigen::MatrixXd scaled_values = r.asDiagonal() * constraint_values;
  EqualityQpResult result;
  int attempts = 0;
  for (double shrink : {1.0, 1e-2, 1e-4}) {
    ++attempts;
    result = solve_equilibrated(scaled_hessian, scaled_constraints, scaled_costs, scaled_values,
                                shrink * options_.primal_regularization, shrink * options_.dual_regularization);
    if (result.status != EqualityQpStatus::kSingular) break;
  }
  result.factorizations = attempts;
  result.primal = s.asDiagonal() * result.primal;
  result.multipliers = r.asDiagonal() * result.multipliers;
  return result;
}

EqualityQpResult EqualityQpSolver::solve_equilibrated(const SparseMatrix& hessian,
                                                      const SparseMatrix& constraint_matrix,
                                                      const Eigen::MatrixXd& linear_costs,
                                                      const Eigen::MatrixXd& constraint_values, double delta,
                                                      double epsilon) {
  const int n = static_cast<int>(hessian.rows());
  const int m = static_cast<int>(constraint_matrix.rows());
  const int rhs_count = static_cast<int>(linear_costs.cols());

  EqualityQpResult result;
  result.primal.setZero(n, rhs_count);
  result.multipliers.setZero(m, rhs_count);

  // 1. Split the variables: E (diagonal-only positive Hessian column) and R (the rest).
  Workspace& w = workspace_;  // buffers kept between solves: no allocation when sizes repeat
  std::vector<int>& kept = w.kept;
  std::vector<int>& eliminated = w.eliminated;
  std::vector<int>& reduced_index = w.reduced_index;
  std::vector<double>& eliminated_inverse_diagonal = w.inverse_diagonal;  // 1/D_e, by original index
  kept.clear();
  eliminated.clear();
  reduced_index.assign(n, -1);
  eliminated_inverse_diagonal.assign(n, 0.0);
  for (int col = 0; col < n; ++col) {
    const int begin = hessian.outerIndexPtr()[col], end = hessian.outerIndexPtr()[col + 1];
    double diagonal = 0.0;
    bool diagonal_only = true;
    for (int i = begin; i < end; ++i) {
      const double value = hessian.valuePtr()[i];
      if (value == 0.0) continue;
      if (hessian.innerIndexPtr()[i] == col) diagonal = value;
      else diagonal_only = false;
    }
    if (diagonal_only && diagonal > 0.0) {
      eliminated.push_back(col);
      eliminated_inverse_diagonal[col] = 1.0 / diagonal;
    } else {
      reduced_index[col] = static_cast<int>(kept.size());
      kept.push_back(col);
    }
  }
  const int nr = static_cast<int>(kept.size());
  const int size = nr + m;
  result.eliminated_variables = static_cast<int>(eliminated.size());

  // 2. The regularised reduced matrix (R) + diag(δI, −εI), both triangles, assembled
  //    column by column in compressed form (rows come out sorted, no triplet sort).
  w.transposed = constraint_matrix.transpose();  // row access to A
  const SparseMatrix& transposed = w.transposed;
  std::vector<int>& starts = w.starts;
  std::vector<int>& rows = w.rows;
  std::vector<double>& values = w.values;
  starts.assign(1, 0);
  rows.clear();
  values.clear();
  std::vector<std::pair<int, double>>& column = w.column;
  for (int c = 0; c < nr; ++c) {
    const int j = kept[c];
    column.clear();
    bool has_diagonal = false;
    for (SparseMatrix::InnerIterator it(hessian, j); it; ++it) {
      const int row = reduced_index[it.row()];
      if (row < 0) continue;
      const double value = it.value() + (row == c ? delta : 0.0);
      has_diagonal = has_diagonal || row == c;
      column.emplace_back(row, value);
    }
    if (!has_diagonal) column.emplace_back(c, delta);
    std::sort(column.begin(), column.end());
    for (const auto& [row, value] : column) {
      rows.push_back(row);
      values.push_back(value);
    }
    for (SparseMatrix::InnerIterator it(constraint_matrix, j); it; ++it) {
      rows.push_back(nr + static_cast<int>(it.row()));
      values.push_back(it.value());
    }
    starts.push_back(static_cast<int>(rows.size()));
  }
  std::vector<double>& accumulator = w.accumulator;
  std::vector<char>& touched = w.touched;
  std::vector<int>& touched_rows = w.touched_rows;
  accumulator.assign(m, 0.0);
  touched.assign(m, 0);
  for (int r = 0; r < m; ++r) {
    touched_rows.clear();
    for (SparseMatrix::InnerIterator it(transposed, r); it; ++it) {
      const int j = static_cast<int>(it.row());
      if (reduced_index[j] >= 0) {  // A_R row r, as rows of this column
        rows.push_back(reduced_index[j]);
        values.push_back(it.value());
        continue;
      }
      // −S column r: −Σ_e A_re A_se / D_e over the eliminated variables e of row r.
      const double weight = it.value() * eliminated_inverse_diagonal[j];
      for (SparseMatrix::InnerIterator jt(constraint_matrix, j); jt; ++jt) {
        const int s = static_cast<int>(jt.row());
        if (!touched[s]) {
          touched[s] = 1;
          touched_rows.push_back(s);
        }
        accumulator[s] -= weight * jt.value();
      }
    }
    if (!touched[r]) {
      touched[r] = 1;
      touched_rows.push_back(r);
    }
    accumulator[r] -= epsilon;
    std::sort(touched_rows.begin(), touched_rows.end());
    for (int s : touched_rows) {
      rows.push_back(nr + s);
      values.push_back(accumulator[s]);
      accumulator[s] = 0.0;
      touched[s] = 0;
    }
    starts.push_back(static_cast<int>(rows.size()));
  }
  const bool same_pattern =
      analysed_ && static_cast<int>(analysis_.column_starts.size()) == size + 1 &&
      analysis_.column_starts == starts && analysis_.row_indices == rows;
  if (!same_pattern) {
    analysis_.column_starts = starts;
    analysis_.row_indices = rows;
    analyse(size, options_.ordering == KktOrdering::kBanded ? banded_order(constraint_matrix, reduced_index, nr)
                                                            : std::vector<int>{});
  }
  result.reused_analysis = same_pattern;

  // 3. Numeric factorisation.
  Analysis& a = analysis_;
  const int factor_nonzeros = a.factor_column_starts[size];
  result.factor_nonzeros = factor_nonzeros;
  std::vector<int>& factor_rows = w.factor_rows;
  std::vector<int>& pattern = w.pattern;
  std::vector<int>& flag = w.flag;
  std::vector<double>& factor_values = w.factor_values;
  std::vector<double>& diagonal = w.diagonal;
  std::vector<double>& work = w.work;
  factor_rows.resize(factor_nonzeros);
  factor_values.resize(factor_nonzeros);
  pattern.resize(size);
  flag.resize(size);
  diagonal.resize(size);
  work.resize(size);
  const int pivots = ldl_numeric(
      size, a.column_starts.data(), a.row_indices.data(), values.data(), a.factor_column_starts.data(),
      a.elimination_parent.data(), a.factor_column_counts.data(), factor_rows.data(), factor_values.data(),
      diagonal.data(), work.data(), pattern.data(), flag.data(), a.permutation.data(),
      a.inverse_permutation.data());
  if (pivots != size) {
    result.status = EqualityQpStatus::kNumericalFailure;
    result.message = "zero pivot in LDL factorisation at column " + std::to_string(pivots);
    return result;
  }
  std::vector<double>& permuted = w.permuted;
  permuted.resize(size);
  auto solve_regularised = [&](Eigen::VectorXd& v) {
    ldl_perm(size, permuted.data(), v.data(), a.permutation.data());
    ldl_lsolve(size, permuted.data(), a.factor_column_starts.data(), factor_rows.data(), factor_values.data());
    ldl_dsolve(size, permuted.data(), diagonal.data());
    ldl_ltsolve(size, permuted.data(), a.factor_column_starts.data(), factor_rows.data(), factor_values.data());
    ldl_permt(size, v.data(), permuted.data(), a.permutation.data());
  };

  // 4. Per right-hand side: iterative refinement on the original system (K). Each step
  //    computes the exact residual (r_x, r_λ) of (K) and the correction that (K) maps to it,
  //    through (R): [r_R; r_λ − A_E D⁻¹ r_E] → (Δx_R, Δλ), then Δx_E = D⁻¹(r_E − A_Eᵀ Δλ).
  //    The first step, from zero, is the plain solve.
  const double hessian_norm = infinity_norm(hessian);
  const double constraint_norm = infinity_norm(constraint_matrix);
  bool all_converged = true;
  double worst_scaled_residual = 0.0;
  Eigen::VectorXd& x = w.x;
  Eigen::VectorXd& lambda = w.lambda;
  Eigen::VectorXd& residual_x = w.residual_x;
  Eigen::VectorXd& residual_lambda = w.residual_lambda;
  Eigen::VectorXd& correction = w.correction;
  x.resize(n);
  lambda.resize(m);
  residual_x.resize(n);
  residual_lambda.resize(m);
  correction.resize(size);
  // r_x = −g − H x − Aᵀλ and r_λ = b − A x, in one pass over the columns.
  // Accumulated in extended precision (long double): refinement with residuals more exact
  // than the working precision converges to a solution accurate to working precision as long
  // as cond(K)·ε_double < 1 (Wilkinson), instead of to a backward-stable one whose forward
  // error grows with cond(K) — which matters for segments of very unequal durations.
  std::vector<long double>& extended = w.extended_residual;
  bool use_extended = false;  // switched on when refinement in double stagnates
  auto update_residual = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& lambda, const auto& g, const auto& b) {
    if (!use_extended) {
      residual_lambda = b;
      for (int col = 0; col < n; ++col) {
        double value = -g[col];
        for (SparseMatrix::InnerIterator it(hessian, col); it; ++it) value -= it.value() * x[it.row()];
        const double xc = x[col];
        for (SparseMatrix::InnerIterator it(constraint_matrix, col); it; ++it) {
          value -= it.value() * lambda[it.row()];
          residual_lambda[it.row()] -= it.value() * xc;
        }
        residual_x[col] = value;
      }
      return;
    }
    extended.assign(b.data(), b.data() + m);
    for (int col = 0; col < n; ++col) {
      long double value = -static_cast<long double>(g[col]);
      for (SparseMatrix::InnerIterator it(hessian, col); it; ++it)
        value -= static_cast<long double>(it.value()) * x[it.row()];
      const long double xc = x[col];
      for (SparseMatrix::InnerIterator it(constraint_matrix, col); it; ++it) {
        value -= static_cast<long double>(it.value()) * lambda[it.row()];
        extended[it.row()] -= static_cast<long double>(it.value()) * xc;
      }
      residual_x[col] = static_cast<double>(value);
    }
    for (int i = 0; i < m; ++i) residual_lambda[i] = static_cast<double>(extended[i]);
  };
  for (int column = 0; column < rhs_count; ++column) {
    use_extended = false;
    const auto g = linear_costs.col(column);
    const auto b = constraint_values.col(column);
    x.setZero();
    lambda.setZero();
    residual_x = -g;  // the residual at (x, λ) = 0
    residual_lambda = b;
    double scaled = std::numeric_limits<double>::infinity();
    double previous = scaled;
    int steps = 0;
    for (;; ++steps) {
      if (steps > 0) update_residual(x, lambda, g, b);
      // Backward errors of each block, relative to the terms that make it up.
      const double x_norm = max_abs(x);
      const double stationarity_scale = 1.0 + max_abs(g) + hessian_norm * x_norm + constraint_norm * max_abs(lambda);
      // Feasibility against the data alone: ‖A‖‖x‖ can be huge through cancellation when
      // the data span many decades, and would excuse unmet equalities.
      const double feasibility_scale = 1.0 + max_abs(b);
      scaled = std::max(max_abs(residual_x) / stationarity_scale, max_abs(residual_lambda) / feasibility_scale);
      if (!std::isfinite(scaled) || scaled <= options_.tolerance || steps > options_.max_refinement_steps) break;
      if (scaled > 0.5 * previous) {  // stagnation: the rounding floor of double residuals,
        // or (K) is singular. Near the floor (1e-12) that is the answer; above it, residuals in
        // long double can take refinement further on an ill-conditioned (K).
        if (use_extended || scaled <= 1e-12) break;
        use_extended = true;          // the next residual, at the same point, in long double
        previous = std::numeric_limits<double>::infinity();
        continue;
      }
      previous = scaled;
      for (int i = 0; i < nr; ++i) correction[i] = residual_x[kept[i]];
      correction.tail(m) = residual_lambda;
      for (int e : eliminated) {
        const double weight = residual_x[e] * eliminated_inverse_diagonal[e];
        if (weight == 0.0) continue;
        for (SparseMatrix::InnerIterator it(constraint_matrix, e); it; ++it) correction[nr + it.row()] -= weight * it.value();
      }
      solve_regularised(correction);
      for (int i = 0; i < nr; ++i) x[kept[i]] += correction[i];
      lambda += correction.tail(m);
      for (int e : eliminated) {
        double dot = 0.0;
        for (SparseMatrix::InnerIterator it(constraint_matrix, e); it; ++it) dot += it.value() * correction[nr + it.row()];
        x[e] += eliminated_inverse_diagonal[e] * (residual_x[e] - dot);
      }
    }
    // The first step is the solve itself; the rest are refinement.
    result.refinement_steps = std::max(result.refinement_steps, std::max(steps - 1, 0));
    result.primal.col(column) = x;
    result.multipliers.col(column) = lambda;
    // Residuals of the original system: the equilibrated ones divided by the (power-of-two,
    // hence exact) scalings, H x + g + Aᵀλ = S⁻¹ r_x and A x − b = R⁻¹ r_λ.
    const Eigen::VectorXd& s_scale = w.variable_scale;
    const Eigen::VectorXd& r_scale = w.constraint_scale;
    for (int i = 0; i < n; ++i)
      result.stationarity_residual = std::max(result.stationarity_residual, std::abs(residual_x[i] / s_scale[i]));
    for (int i = 0; i < m; ++i)
      result.feasibility_residual = std::max(result.feasibility_residual, std::abs(residual_lambda[i] / r_scale[i]));
    if (!std::isfinite(scaled)) {
      result.status = EqualityQpStatus::kNumericalFailure;
      result.message = "non-finite values in the solution";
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
