#pragma once
// The same QP as dual_active_set_qp.h solved by Ipopt (interior point, exact Hessian,
// sequential MUMPS): an independent second backend, used to cross-check our solver and
// selectable with `snapplan plan --solver ipopt`.
//
// Debian's Ipopt 3.11 uses sequential MUMPS, which is not thread-safe: every call takes one
// process-wide mutex (docs/dependencies.md).
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/equality_qp.h"

namespace snapplan::solvers {

struct IpoptQpOptions {
  double tolerance = 1e-10;  // Ipopt's "tol" (scaled NLP error)
  int max_iterations = 3000;
  bool valid(std::string* why) const;
};

// The QP of dual_active_set_qp.h with sparse matrices: what large problems (hundreds of
// segments) are built as, since their dense form would not fit (n² entries).
struct SparseQp {
  SparseMatrix hessian;          // n × n, both triangles
  Eigen::VectorXd linear_cost;   // n
  SparseMatrix equality_matrix;  // m_e × n
  Eigen::VectorXd equality_values;
  SparseMatrix inequality_matrix;  // m_i × n
  Eigen::VectorXd inequality_values;

  int variables() const { return static_cast<int>(hessian.rows()); }
  std::string invalid_reason() const;
  DenseQp dense() const;
};

// Status, x, λ, μ and residuals as DualActiveSetQp reports them (μ ≥ 0 for A_in x ≤ b_in);
// active_set lists the inequalities with μᵢ > 1e-8 (an interior point has no exact one).
// The Jacobian and Hessian are passed to Ipopt sparse, so the cost per iteration is that of
// a sparse factorisation. Throws std::invalid_argument when problem.invalid_reason() is not
// empty.
QpResult solve_with_ipopt(const SparseQp& problem, const IpoptQpOptions& options = {});
QpResult solve_with_ipopt(const DenseQp& problem, const IpoptQpOptions& options = {});

}  // namespace snapplan::solvers
