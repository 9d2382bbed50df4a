#include "snapplan/solvers/equality_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

extern "C" {  // ldl.h lacks extern "C" (docs/dependencies.md)
#include <amd.h>
#include <ldl.h>
}

namespace snapplan::solvers {

std::string_view to_string(EqualityQpStatus status) {
  switch (status) {
    case EqualityQpStatus::kNotRun:
      return "not_run";
    case EqualityQpStatus::kOptimal:
      return "optimal";
    case EqualityQpStatus::kSingular:
      return "singular";
    case EqualityQpStatus::kNumericalFailure:
      return "numerical_failure";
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
std::vector<int> banded_order(const SparseMatrix& constraints, const std::vector<int>& reduced_index,
                              int kept) {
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
    for (int i = bucket_start[col + 1]; i < bucket_start[col + 2]; ++i)
      order.push_back(kept + rows_by_anchor[i]);
    if (reduced_index[col] >= 0) order.push_back(reduced_index[col]);
  }
  return order;
}

}  // namespace

void EqualityQpSolver::analyse(int size, std::vector<int> permutation) {
  Analysis& a = analysis_;
  a.inverse_permutation.resize(size);
  if (permutation.empty() && size > 0) {  // nothing to order when every variable was eliminated
    permutation.resize(size);
    if (amd_order(size, a.column_starts.data(), a.row_indices.data(), permutation.data(), nullptr, nullptr) !=
        AMD_OK)
      throw std::runtime_error("AMD ordering failed");
  }
  a.permutation = std::move(permutation);
  a.factor_column_starts.resize(size + 1);
  a.elimination_parent.resize(size);
  a.factor_column_counts.resize(size);
  std::vector<int> flag(size);
  ldl_symbolic(size, a.column_starts.data(), a.row_indices.data(), a.factor_column_starts.data(),
               a.elimination_parent.data(), a.factor_column_counts.data(), flag.data(), a.permutation.data(),
               a.inverse_permutation.data());
  analysed_ = true;
}

namespace {

// Ruiz equilibration of K = [H Aᵀ; A 0]: diagonal scalings s (variables) and r (constraints)
// such that every row of diag(s, r) K diag(s, r) has ∞-norm close to 1. Without it, very
// unequal segment durations (ratios of 100 and more) spread the entries of K over many
// decades, and a fixed regularisation dominates the small ones.
void equilibrate(const SparseMatrix& hessian, const SparseMatrix& constraints, Eigen::VectorXd& s,
                 Eigen::VectorXd& r) {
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
  factored_.hessian = s.asDiagonal() * hessian * s.asDiagonal();
  factored_.constraints = r.asDiagonal() * constraint_matrix * s.asDiagonal();
  const SparseMatrix& scaled_hessian = factored_.hessian;
  const SparseMatrix& scaled_constraints = factored_.constraints;
  // Refinement converges when δ‖K⁻¹‖ < 1. On ill-conditioned problems (segments whose
  // durations differ by 100× and more) it may not at the default δ, ε: then factor again
  // with them 100 and 10⁴ times smaller (same analysis, numeric work only). A zero pivot
  // needs the opposite: the reduced matrix is singular in exact arithmetic (an equality
  // given twice, with a variable that only the equalities pin), so factor again with δ, ε
  // 100 and 10⁴ times larger — refinement against the unregularised (K) then still solves a
  // consistent system (the error left lies in K's null space, where λ is not unique).
  const Eigen::MatrixXd scaled_costs = s.asDiagonal() * linear_costs;
  const Eigen::MatrixXd scaled_values = r.asDiagonal() * constraint_values;
  EqualityQpResult result;
  int attempts = 0;
  constexpr double kSmaller[] = {1e-2, 1e-4}, kLarger[] = {1e2, 1e4};
  int smaller = 0, larger = 0;
  for (double scale = 1.0;;) {
    ++attempts;
    result = solve_equilibrated(scaled_hessian, scaled_constraints, scaled_costs, scaled_values,
                                scale * options_.primal_regularization, scale * options_.dual_regularization);
    if (result.status == EqualityQpStatus::kSingular && smaller < 2)
      scale = kSmaller[smaller++];
    else if (zero_pivot_ && larger < 2)
      scale = kLarger[larger++];
    else
      break;
  }
  result.factorizations = attempts;
  factored_.usable = result.optimal();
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

  const int kept = split_variables(hessian);
  factored_.kept = kept;
  result.eliminated_variables = n - kept;
  assemble_reduced(hessian, constraint_matrix, kept, delta, epsilon);
  result.reused_analysis = reuse_or_analyse(constraint_matrix, kept);
  result.factor_nonzeros = analysis_.factor_column_starts[kept + m];
  const int pivots = factorize(kept + m);
  zero_pivot_ = pivots != kept + m;
  if (zero_pivot_) {
    result.status = EqualityQpStatus::kNumericalFailure;
    result.message = "zero pivot in LDL factorisation at column " + std::to_string(pivots);
    return result;
  }

  // 4. Per right-hand side: iterative refinement on the original system (K).
  const Norms norms{infinity_norm(hessian), infinity_norm(constraint_matrix)};
  factored_.norms = norms;
  bool all_converged = true;
  double worst_scaled_residual = 0.0;
  for (int column = 0; column < rhs_count; ++column) {
    const Refinement refinement = refine(hessian, constraint_matrix, linear_costs.col(column),
                                         constraint_values.col(column), kept, norms, options_.tolerance);
    // The first step is the solve itself; the rest are refinement.
    result.refinement_steps = std::max(result.refinement_steps, std::max(refinement.steps - 1, 0));
    Workspace& w = workspace_;
    result.primal.col(column) = w.x;
    result.multipliers.col(column) = w.lambda;
    // Residuals of the original system: the equilibrated ones divided by the (power-of-two,
    // hence exact) scalings, H x + g + Aᵀλ = S⁻¹ r_x and A x − b = R⁻¹ r_λ.
    for (int i = 0; i < n; ++i)
      result.stationarity_residual =
          std::max(result.stationarity_residual, std::abs(w.residual_x[i] / w.variable_scale[i]));
    for (int i = 0; i < m; ++i)
      result.feasibility_residual =
          std::max(result.feasibility_residual, std::abs(w.residual_lambda[i] / w.constraint_scale[i]));
    if (!std::isfinite(refinement.scaled_residual)) {
      result.status = EqualityQpStatus::kNumericalFailure;
      result.message = "non-finite values in the solution";
      return result;
    }
    worst_scaled_residual = std::max(worst_scaled_residual, refinement.scaled_residual);
    if (refinement.scaled_residual > options_.acceptable_tolerance) all_converged = false;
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

double EqualityQpSolver::solve_again(const Eigen::Ref<const Eigen::VectorXd>& linear_cost,
                                     const Eigen::Ref<const Eigen::VectorXd>& constraint_values,
                                     Eigen::VectorXd& primal, Eigen::VectorXd& multipliers,
                                     double tolerance) {
  const Factored& f = factored_;
  Workspace& w = workspace_;
  if (!f.usable || linear_cost.size() != f.hessian.rows() || constraint_values.size() != f.constraints.rows())
    throw std::invalid_argument("EqualityQpSolver::solve_again: no optimal solve() of this size before");
  w.scaled_cost = w.variable_scale.cwiseProduct(linear_cost);
  w.scaled_values = w.constraint_scale.cwiseProduct(constraint_values);
  const Refinement refinement =
      refine(f.hessian, f.constraints, w.scaled_cost, w.scaled_values, f.kept, f.norms, tolerance);
  primal = w.variable_scale.cwiseProduct(w.x);
  multipliers = w.constraint_scale.cwiseProduct(w.lambda);
  return refinement.scaled_residual;
}

// 1. Split the variables: E (diagonal-only positive Hessian column) and R (the rest).
int EqualityQpSolver::split_variables(const SparseMatrix& hessian) {
  const int n = static_cast<int>(hessian.rows());
  Workspace& w = workspace_;  // buffers kept between solves: no allocation when sizes repeat
  w.kept.clear();
  w.eliminated.clear();
  w.reduced_index.assign(n, -1);
  w.inverse_diagonal.assign(n, 0.0);  // 1/D_e, by original index
  for (int col = 0; col < n; ++col) {
    const int begin = hessian.outerIndexPtr()[col], end = hessian.outerIndexPtr()[col + 1];
    double diagonal = 0.0;
    bool diagonal_only = true;
    for (int i = begin; i < end; ++i) {
      const double value = hessian.valuePtr()[i];
      if (value == 0.0) continue;
      if (hessian.innerIndexPtr()[i] == col)
        diagonal = value;
      else
        diagonal_only = false;
    }
    if (diagonal_only && diagonal > 0.0) {
      w.eliminated.push_back(col);
      w.inverse_diagonal[col] = 1.0 / diagonal;
    } else {
      w.reduced_index[col] = static_cast<int>(w.kept.size());
      w.kept.push_back(col);
    }
  }
  return static_cast<int>(w.kept.size());
}

// 2. The regularised reduced matrix (R) + diag(δI, −εI), both triangles, assembled column
//    by column in compressed form (rows come out sorted, no triplet sort): first the kept
//    variables' columns [H_RR + δI; A_R], then the constraints' [A_Rᵀ; −S − εI].
void EqualityQpSolver::assemble_reduced(const SparseMatrix& hessian, const SparseMatrix& constraint_matrix,
                                        int kept, double delta, double epsilon) {
  Workspace& w = workspace_;
  w.starts.assign(1, 0);
  w.rows.clear();
  w.values.clear();
  for (int c = 0; c < kept; ++c) {
    const int j = w.kept[c];
    w.column.clear();
    bool has_diagonal = false;
    for (SparseMatrix::InnerIterator it(hessian, j); it; ++it) {
      const int row = w.reduced_index[it.row()];
      if (row < 0) continue;
      const double value = it.value() + (row == c ? delta : 0.0);
      has_diagonal = has_diagonal || row == c;
      w.column.emplace_back(row, value);
    }
    if (!has_diagonal) w.column.emplace_back(c, delta);
    std::sort(w.column.begin(), w.column.end());
    for (const auto& [row, value] : w.column) {
      w.rows.push_back(row);
      w.values.push_back(value);
    }
    for (SparseMatrix::InnerIterator it(constraint_matrix, j); it; ++it) {
      w.rows.push_back(kept + static_cast<int>(it.row()));
      w.values.push_back(it.value());
    }
    w.starts.push_back(static_cast<int>(w.rows.size()));
  }
  assemble_constraint_columns(constraint_matrix, kept, epsilon);
}

void EqualityQpSolver::assemble_constraint_columns(const SparseMatrix& constraint_matrix, int kept,
                                                   double epsilon) {
  Workspace& w = workspace_;
  const int m = static_cast<int>(constraint_matrix.rows());
  w.transposed = constraint_matrix.transpose();  // row access to A
  w.accumulator.assign(m, 0.0);
  w.touched.assign(m, 0);
  for (int r = 0; r < m; ++r) {
    w.touched_rows.clear();
    for (SparseMatrix::InnerIterator it(w.transposed, r); it; ++it) {
      const int j = static_cast<int>(it.row());
      if (w.reduced_index[j] >= 0) {  // A_R row r, as rows of this column
        w.rows.push_back(w.reduced_index[j]);
        w.values.push_back(it.value());
        continue;
      }
      // −S column r: −Σ_e A_re A_se / D_e over the eliminated variables e of row r.
      const double weight = it.value() * w.inverse_diagonal[j];
      for (SparseMatrix::InnerIterator jt(constraint_matrix, j); jt; ++jt) {
        const int s = static_cast<int>(jt.row());
        if (!w.touched[s]) {
          w.touched[s] = 1;
          w.touched_rows.push_back(s);
        }
        w.accumulator[s] -= weight * jt.value();
      }
    }
    if (!w.touched[r]) {
      w.touched[r] = 1;
      w.touched_rows.push_back(r);
    }
    w.accumulator[r] -= epsilon;
    std::sort(w.touched_rows.begin(), w.touched_rows.end());
    for (int s : w.touched_rows) {
      w.rows.push_back(kept + s);
      w.values.push_back(w.accumulator[s]);
      w.accumulator[s] = 0.0;
      w.touched[s] = 0;
    }
    w.starts.push_back(static_cast<int>(w.rows.size()));
  }
}

// The symbolic analysis of the last solve when the pattern is the same; true then.
bool EqualityQpSolver::reuse_or_analyse(const SparseMatrix& constraint_matrix, int kept) {
  const Workspace& w = workspace_;
  const int size = kept + static_cast<int>(constraint_matrix.rows());
  const bool same_pattern = analysed_ && static_cast<int>(analysis_.column_starts.size()) == size + 1 &&
                            analysis_.column_starts == w.starts && analysis_.row_indices == w.rows;
  if (!same_pattern) {
    analysis_.column_starts = w.starts;
    analysis_.row_indices = w.rows;
    analyse(size, options_.ordering == KktOrdering::kBanded
                      ? banded_order(constraint_matrix, w.reduced_index, kept)
                      : std::vector<int>{});
  }
  return same_pattern;
}

// 3. Numeric LDLᵀ factorisation of (R); the number of pivots (size when it succeeded).
int EqualityQpSolver::factorize(int size) {
  Workspace& w = workspace_;
  Analysis& a = analysis_;  // ldl.h takes non-const pointers
  const int factor_nonzeros = a.factor_column_starts[size];
  w.factor_rows.resize(factor_nonzeros);
  w.factor_values.resize(factor_nonzeros);
  w.pattern.resize(size);
  w.flag.resize(size);
  w.diagonal.resize(size);
  w.work.resize(size);
  w.permuted.resize(size);
  return ldl_numeric(size, a.column_starts.data(), a.row_indices.data(), w.values.data(),
                     a.factor_column_starts.data(), a.elimination_parent.data(),
                     a.factor_column_counts.data(), w.factor_rows.data(), w.factor_values.data(),
                     w.diagonal.data(), w.work.data(), w.pattern.data(), w.flag.data(), a.permutation.data(),
                     a.inverse_permutation.data());
}

// v ← (R)⁻¹ v with the factors.
void EqualityQpSolver::solve_regularised(Eigen::VectorXd& v) {
  Workspace& w = workspace_;
  Analysis& a = analysis_;  // ldl.h takes non-const pointers
  const int size = static_cast<int>(v.size());
  ldl_perm(size, w.permuted.data(), v.data(), a.permutation.data());
  ldl_lsolve(size, w.permuted.data(), a.factor_column_starts.data(), w.factor_rows.data(),
             w.factor_values.data());
  ldl_dsolve(size, w.permuted.data(), w.diagonal.data());
  ldl_ltsolve(size, w.permuted.data(), a.factor_column_starts.data(), w.factor_rows.data(),
              w.factor_values.data());
  ldl_permt(size, v.data(), w.permuted.data(), a.permutation.data());
}

// r_x = −g − H x − Aᵀλ and r_λ = b − A x at the workspace's (x, λ), in one pass over the
// columns. `extended`: accumulated in long double — refinement with residuals more exact
// than the working precision converges to a solution accurate to working precision as long
// as cond(K)·ε_double < 1 (Wilkinson), instead of to a backward-stable one whose forward
// error grows with cond(K), which matters for segments of very unequal durations.
void EqualityQpSolver::update_residual(const SparseMatrix& hessian, const SparseMatrix& constraint_matrix,
                                       const Eigen::Ref<const Eigen::VectorXd>& g,
                                       const Eigen::Ref<const Eigen::VectorXd>& b, bool extended) {
  Workspace& w = workspace_;
  const int n = static_cast<int>(hessian.rows());
  const int m = static_cast<int>(constraint_matrix.rows());
  const Eigen::VectorXd& x = w.x;
  const Eigen::VectorXd& lambda = w.lambda;
  if (!extended) {
    w.residual_lambda = b;
    for (int col = 0; col < n; ++col) {
      double value = -g[col];
      for (SparseMatrix::InnerIterator it(hessian, col); it; ++it) value -= it.value() * x[it.row()];
      const double xc = x[col];
      for (SparseMatrix::InnerIterator it(constraint_matrix, col); it; ++it) {
        value -= it.value() * lambda[it.row()];
        w.residual_lambda[it.row()] -= it.value() * xc;
      }
      w.residual_x[col] = value;
    }
    return;
  }
  std::vector<long double>& residual = w.extended_residual;
  residual.assign(b.data(), b.data() + m);
  for (int col = 0; col < n; ++col) {
    long double value = -static_cast<long double>(g[col]);
    for (SparseMatrix::InnerIterator it(hessian, col); it; ++it)
      value -= static_cast<long double>(it.value()) * x[it.row()];
    const long double xc = x[col];
    for (SparseMatrix::InnerIterator it(constraint_matrix, col); it; ++it) {
      value -= static_cast<long double>(it.value()) * lambda[it.row()];
      residual[it.row()] -= static_cast<long double>(it.value()) * xc;
    }
    w.residual_x[col] = static_cast<double>(value);
  }
  for (int i = 0; i < m; ++i) w.residual_lambda[i] = static_cast<double>(residual[i]);
}

// One refinement step: the correction that (K) maps to the residual (r_x, r_λ), through
// (R): [r_R; r_λ − A_E D⁻¹ r_E] → (Δx_R, Δλ), then Δx_E = D⁻¹(r_E − A_Eᵀ Δλ); added to (x, λ).
void EqualityQpSolver::apply_correction(const SparseMatrix& constraint_matrix, int kept) {
  Workspace& w = workspace_;
  const int m = static_cast<int>(constraint_matrix.rows());
  Eigen::VectorXd& correction = w.correction;
  for (int i = 0; i < kept; ++i) correction[i] = w.residual_x[w.kept[i]];
  correction.tail(m) = w.residual_lambda;
  for (int e : w.eliminated) {
    const double weight = w.residual_x[e] * w.inverse_diagonal[e];
    if (weight == 0.0) continue;
    for (SparseMatrix::InnerIterator it(constraint_matrix, e); it; ++it)
      correction[kept + it.row()] -= weight * it.value();
  }
  solve_regularised(correction);
  for (int i = 0; i < kept; ++i) w.x[w.kept[i]] += correction[i];
  w.lambda += correction.tail(m);
  for (int e : w.eliminated) {
    double dot = 0.0;
    for (SparseMatrix::InnerIterator it(constraint_matrix, e); it; ++it)
      dot += it.value() * correction[kept + it.row()];
    w.x[e] += w.inverse_diagonal[e] * (w.residual_x[e] - dot);
  }
}

// Iterative refinement of one right-hand side from (x, λ) = 0 (the first step is the plain
// solve), until the scaled residual meets the tolerance, stagnates or the step limit.
EqualityQpSolver::Refinement EqualityQpSolver::refine(const SparseMatrix& hessian,
                                                      const SparseMatrix& constraint_matrix,
                                                      const Eigen::Ref<const Eigen::VectorXd>& g,
                                                      const Eigen::Ref<const Eigen::VectorXd>& b, int kept,
                                                      const Norms& norms, double tolerance) {
  Workspace& w = workspace_;
  const int n = static_cast<int>(hessian.rows());
  const int m = static_cast<int>(constraint_matrix.rows());
  w.x.setZero(n);
  w.lambda.setZero(m);
  w.residual_x = -g;  // the residual at (x, λ) = 0
  w.residual_lambda = b;
  w.correction.resize(kept + m);
  bool extended = false;  // switched on when refinement in double stagnates
  double scaled = std::numeric_limits<double>::infinity();
  double previous = scaled;
  int steps = 0;
  for (;; ++steps) {
    if (steps > 0) update_residual(hessian, constraint_matrix, g, b, extended);
    // Backward errors of each block, relative to the terms that make it up.
    const double stationarity_scale =
        1.0 + max_abs(g) + norms.hessian * max_abs(w.x) + norms.constraints * max_abs(w.lambda);
    // Feasibility against the data alone: ‖A‖‖x‖ can be huge through cancellation when the
    // data span many decades, and would excuse unmet equalities.
    const double feasibility_scale = 1.0 + max_abs(b);
    scaled =
        std::max(max_abs(w.residual_x) / stationarity_scale, max_abs(w.residual_lambda) / feasibility_scale);
    if (!std::isfinite(scaled) || scaled <= tolerance || steps > options_.max_refinement_steps) break;
    if (scaled > 0.5 * previous) {  // stagnation: the rounding floor of double residuals, or
      // (K) is singular. Near the floor (1e-12) that is the answer; above it, residuals in
      // long double can take refinement further on an ill-conditioned (K).
      if (extended || scaled <= 1e-12) break;
      extended = true;  // the next residual, at the same point, in long double
      previous = std::numeric_limits<double>::infinity();
      continue;
    }
    previous = scaled;
    apply_correction(constraint_matrix, kept);
  }
  return {steps, scaled};
}

}  // namespace snapplan::solvers
