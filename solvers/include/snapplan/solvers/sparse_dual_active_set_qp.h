#pragma once
// Sparse convex QP with equalities and inequalities, by the dual active-set method of
// Goldfarb and Idnani (1983) in range-space form: the equality-constrained KKT matrix is
// factored once, and the active inequalities enter only through their small Schur
// complement (the approach of QPSchur, Bartlett and Biegler 2006).
//
// Problem (QP) as in dual_active_set_qp.h, with sparse matrices (SparseQp):
//
//   minimise ½ xᵀHx + gᵀx   subject to   A x = b,   G x ≤ h.
//
// 1. K = [H Aᵀ; A 0] is factored once (EqualityQpSolver: equilibration, sparse LDLᵀ,
//    refinement). x₀ solves the equality-constrained problem; for an inequality row gⱼ,
//    uⱼ = K⁻¹[gⱼ; 0] (its primal part) is the direction in which a unit multiplier on row j
//    moves the minimiser. For an active set W, x = x₀ − U_W μ_W with S μ_W = G_W x₀ − h_W,
//    S = G_W U_W = G_W H_A⁻¹ G_Wᵀ (H_A⁻¹: the inverse of H on null(A)), symmetric and
//    positive definite while the active rows are independent on null(A).
// 2. The dual method: from x₀ with W = ∅, the most violated row p is made active by a
//    step x ← x − t z, μ_W ← μ_W − t r, μ_p ← μ_p + t, where r = S⁻¹ G_W u_p and
//    z = u_p − U_W r = K⁻¹[g_p − G_Wᵀ r; 0] (a second solve: U_W is never stored). The
//    full step t = (g_pᵀx − h_p)/(g_pᵀz) makes p active; a shorter one is taken when an
//    active multiplier would turn negative, and that row leaves W. Every iterate is dual
//    feasible and the objective only grows. g_pᵀz = g_pᵀu_p − ‖L⁻¹G_W u_p‖² is the square
//    of the new diagonal of S's Cholesky factor L: when it vanishes, g_p depends on the
//    active rows, and if no multiplier can shrink either, p cannot be satisfied: (QP) is
//    infeasible, and p is the row named.
// 3. S = L Lᵀ is updated by appending a row when a constraint enters (O(q²)) and by Givens
//    rotations when one leaves (O(q²)), q = |W|. A step costs two sparse solves with K, a
//    product with G and O(q²): memory stays O(nnz(K's factor) + nnz(G) + q²).
// 4. λ follows the steps (each solve gives its multipliers too), so H x + g + Aᵀλ + Gᵀμ = 0
//    holds along the path up to the directions' accuracy. At the end, Newton passes on the
//    KKT system of W (μ_W += S⁻¹(G_W x − h_W), then one solve with the residuals as
//    right-hand side) bring the point to full accuracy; a multiplier they turn negative
//    releases its row, a row they push past its bound enters, and the method goes on. The
//    point returned as optimal has every row checked at it; its residuals are its own.
// 5. Numerical safeguards, because L accumulates the rounding of every direction it was
//    built from (hundreds of nearly parallel rows under motion limits): r is refined
//    against S itself (G_W z is the residual of S r = G_W u_p); the pivot is taken as the
//    quadratic form zᵀHz, which rounding in z enters squared, and a row counts as
//    independent only when that agrees with g_pᵀu_p − ‖y‖² and is clear of zero relative to
//    u_pᵀHu_p; a row that nothing free moves (u_pᵀHu_p at rounding level) is dependent.
//
// 6. Precondition, as for EqualityQpSolver: H positive definite on null(A); the dense
//    method checks it, this one cannot cheaply. When the equality-constrained solve
//    stagnates, (QP) is called infeasible only if A x = b alone has no solution (a
//    minimum-norm solve on the same A, b); otherwise H is singular on null(A) and the
//    status is a numerical failure. When the regularised solve meets its backward-error
//    tolerance on such a problem anyway, its answer is one for a problem within that
//    tolerance: callers that need a unique minimiser check it structurally (the planner
//    does, in planner::validate).
//
// Compared with the dense method (dual_active_set_qp.h), which pays O(n³) to set up, this
// pays O(nnz) per step: it is the one for problems of hundreds of segments or with few
// active rows. It takes the same options and returns the same QpResult.
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/equality_qp.h"
#include "snapplan/solvers/sparse_qp.h"

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include <optional>
#include <string>
#include <vector>

namespace snapplan::solvers {

class SparseDualActiveSetQp {
 public:
  explicit SparseDualActiveSetQp(DualActiveSetOptions options = {});

  // Solves from the equality-constrained minimum, or — with a guess of the active set —
  // from the minimum on the guessed rows (those with negative multipliers released first).
  // Throws std::invalid_argument when problem.invalid_reason() is not empty.
  QpResult solve(const SparseQp& problem, const std::vector<int>& active_set_guess = {});

  // The problem last given to solve() with its inequalities replaced by rows x ≤ values,
  // from a guess of the active set (indices into these rows): K's factorisation is reused,
  // so a problem re-solved with other rows (refined corridors) pays for its steps only.
  QpResult solve_with(const SparseMatrix& rows, const Eigen::VectorXd& values,
                      const std::vector<int>& active_set_guess);

 private:
  // Rows of G scaled to unit norm, by row for the products G_W u and by column for G x.
  void set_up_rows();
  QpResult run(const std::vector<int>& active_set_guess);
  // u = K⁻¹[Σ weights_j g_j; 0] over the rows `rows` (primal part).
  bool direction(const std::vector<int>& rows, const Eigen::VectorXd& weights, Eigen::VectorXd& u);
  // What adding row p to W takes: u_p, y = L⁻¹G_W u_p, r = L⁻ᵀy, z and its multipliers
  // (when anything moves g_pᵀx), the new pivot g_pᵀz, and whether p is independent of W
  // on null(A). False when a solve broke down.
  struct Step {
    Eigen::VectorXd u, y, r, z, z_multipliers;
    std::vector<int> rows;  // W and p, the rows of z's right-hand side
    double curvature = 0.0;
    bool independent = false;
  };
  bool schur_step(int p, Step& step);
  void append(int p, const Step& step);  // p independent of W (step.independent)
  void remove(int position);
  // The minimum on W taken as equalities, by Newton passes from the current (x, λ, μ_W).
  bool minimise_on_active_set();
  void start_from(const std::vector<int>& guess);
  int most_violated() const;
  // Makes p active (partial steps drop rows on the way); the result that ends the solve
  // otherwise (infeasible, limits, breakdown).
  std::optional<QpResult> add_violated(int p);
  // add_violated on the most violated row until none is (nullopt) or the solve ends.
  std::optional<QpResult> add_violated_rows();
  void update_values();  // v = G x − h
  QpResult finish(QpStatus status, std::string message);

  DualActiveSetOptions options_;
  SparseQp problem_;
  EqualityQpSolver kkt_;
  EqualityQpStatus kkt_status_ = EqualityQpStatus::kNotRun;
  std::string kkt_message_;
  QpStatus kkt_failure_ = QpStatus::kNumericalFailure;      // what (QP) is when the base solve failed
  Eigen::SparseMatrix<double, Eigen::RowMajor, int> rows_;  // G, rows scaled to unit norm
  SparseMatrix columns_;                                    // the same, by column
  Eigen::VectorXd bounds_;                                  // h, scaled alike
  Eigen::VectorXd row_scales_;
  double hessian_norm_ = 0.0;    // ‖H‖∞
  Eigen::VectorXd zero_values_;  // b = 0 for the directions
  Eigen::VectorXd x0_, lambda0_, x_, values_, lambda_, scratch_, direction_multipliers_;
  // The active set: rows, multipliers, Cholesky factor of S (first q rows and columns used).
  std::vector<int> active_;
  std::vector<char> is_active_;
  Eigen::VectorXd multipliers_;
  Eigen::MatrixXd factor_;
  int iterations_ = 0;
};

}  // namespace snapplan::solvers
