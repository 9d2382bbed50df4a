#pragma once
// The same QP as dual_active_set_qp.h solved by Ipopt (interior point, exact Hessian,
// sequential MUMPS): an independent second backend, used to cross-check our solver and
// selectable with `snapplan plan --solver ipopt`.
//
// Debian's Ipopt 3.11 uses sequential MUMPS, which is not thread-safe: every call takes one
// process-wide mutex (docs/dependencies.md).
#include "snapplan/solvers/build_config.h"
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/sparse_qp.h"

namespace snapplan::solvers {

struct IpoptQpOptions {
  double tolerance = 1e-10;  // Ipopt's "tol" (scaled NLP error)
  int max_iterations = 3000;
  bool valid(std::string* why) const;
};

// Status, x, λ, μ and residuals as DualActiveSetQp reports them (μ ≥ 0 for A_in x ≤ b_in);
// active_set lists the inequalities with μᵢ > 1e-8 (an interior point has no exact one).
// The Jacobian and Hessian are passed to Ipopt sparse, so the cost per iteration is that of
// a sparse factorisation. Throws std::invalid_argument when problem.invalid_reason() is not
// empty.
QpResult solve_with_ipopt(const SparseQp& problem, const IpoptQpOptions& options = {});
QpResult solve_with_ipopt(const DenseQp& problem, const IpoptQpOptions& options = {});

}  // namespace snapplan::solvers
