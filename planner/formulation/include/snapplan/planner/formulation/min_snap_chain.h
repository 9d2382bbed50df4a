#pragma once
// The equality-constrained problem of MinSnapProblem (one axis, nondimensional) solved over
// the derivatives at its keyframes instead of its coefficients: the chain solver.
//
// Unknowns: zᵢ = (x, x′, …, x⁽ᵏ⁾) at keyframe i = 0..m (b = k + 1 values; those the pattern
// fixes are known). Continuity of orders 0..k at interior keyframes is then built in, since
// both neighbouring segments meet the same zᵢ.
//
// 1. The Legendre block eliminated analytically. Given its end derivatives ζ = (z_w, z_w+1),
//    segment w's Taylor part is z_w itself (c_{n−k+j} = z_{w,j}/j!, legendre_basis.h), and its
//    Legendre coefficients a solve   min aᵀ D a  s.t.  M a = r(ζ)   (D = diag(T/(2p+1)): the
//    snap cost; M: the start value of order k and the end values of orders 0..k of the
//    Legendre functions; r: what the Taylor part leaves of ζ). So a = D⁻¹Mᵀ(MD⁻¹Mᵀ)⁻¹ r and
//    the segment's cost is ζᵀ Q_w ζ. Both scale exactly with the duration T: with
//    ζ̂ = diag(Tᵈ) ζ (d the derivative order of each entry),
//        Q_w = T^{1−2k} diag(Tᵈ) Q₁ diag(Tᵈ),      a = T^{−k} K₁ ζ̂,
//    where Q₁ and K₁ are computed once per basis at T = 1. This needs M to have full row
//    rank, k + 2 ≤ n − k: n ≥ 2k + 2 (applies()).
// 2. The cost Σ_w ζ_wᵀ Q_w ζ_w is block tridiagonal in z with b × b blocks; fixed entries
//    move to the right-hand side, and the system of the free entries alone — still block
//    tridiagonal, f × f blocks for f the most free entries at any keyframe (k at a keyframe
//    fixing only the position), padded with identity rows where a keyframe has fewer — is
//    positive definite whenever the problem has a unique optimum. Each segment adds its Q_w
//    straight onto the free entries (the system over every entry of z is never stored), the
//    system is factored in place by solvers::BlockTridiagonalCholesky (a Riccati sweep over
//    keyframes) and solved for every axis sharing the pattern. The residual is then the free
//    part of the cost's gradient Σ_w Q_w ζ_w at the solution, from each Q_w again: memory is
//    the factor, z and the coefficients (about 0.7 kB per keyframe for x, y, z at n = 10).
// Cost per segment: one f × f Cholesky and a few f × f products, under 1 kflop for snap —
// against MinSnapProblem's sparse KKT with regularisation and refinement. The optimum is the
// same (the reduction is exact), and so is the coefficient vector returned.
//
// The envelope theorem gives the optimal cost's derivative in each duration from the same
// quantities: ∂J/∂T_w = ζ_wᵀ (∂Q_w/∂T_w) ζ_w at the optimal z (the fixed values do not
// depend on T).
#include "snapplan/planner/formulation/min_snap_problem.h"
#include "snapplan/solvers/block_tridiagonal.h"

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace snapplan::planner {

class MinSnapChain {
 public:
  // The boundary system's scaled residual above which a solve is refused (the caller then
  // takes MinSnapProblem's sparse path): the sparse solver's own acceptable tolerance.
  static constexpr double kAcceptableResidual = 1e-9;

  // True when the reduction is exact for this basis and pattern: n ≥ 2k + 2 and no order
  // above k fixed anywhere.
  static bool applies(const LegendreBasis& basis, const FixedPattern& pattern);

  // Solves for each column's fixed values (fixed[c][i]: keyframe i of column c, set where the
  // pattern is) at nondimensional durations T̃_w. coefficients: (n·m) × columns, MinSnapProblem's
  // variable order. False, with message(), when the boundary system is not numerically
  // positive definite or its residual is over kAcceptableResidual.
  bool solve(const LegendreBasis& basis, const std::vector<double>& durations, const FixedPattern& pattern,
             const std::vector<const std::vector<FixedValues>*>& fixed, Eigen::MatrixXd& coefficients);
  const std::string& message() const { return message_; }
  // The last solve's relative backward error ‖Kz − F‖∞ / (‖K‖∞‖z‖∞ + ‖F‖∞), worst column.
  double residual() const { return residual_; }
  // The number of equality conditions the problem has (MinSnapProblem's rows).
  int conditions() const { return conditions_; }
  // The same for any pattern whose fixed orders are at most k: per knot and order 0..k, a
  // fixed value is one condition at an end and two inside (both segments meet it), a free one
  // inside is one (continuity).
  static int condition_count(const FixedPattern& pattern, int minimized_derivative);

  // ∂J/∂T̃_w of column c's optimal cost, at the last successful solve.
  Eigen::VectorXd duration_gradient(int column) const;

 private:
  struct UnitTables {
    int coefficients = 0, minimized_derivative = 0;
    Eigen::MatrixXd cost;                   // Q₁, 2b × 2b
    Eigen::MatrixXd legendre_rows;          // K₁ᵀ, 2b × (n − k): a row of K₁ per column
    std::vector<double> factorial_inverse;  // 1/j!, j < k
  };
  // One segment's coefficients (out: n) from its end derivatives z (2b: z_w then z_w+1) and
  // scale = T^{−k}; B = b when unrolled, else 0.
  template <int B>
  static void recover_segment(const UnitTables& tables, int runtime_b, double duration, double scale,
                              const double* z, double* out);
  void prepare_tables(const LegendreBasis& basis);
  void layout(const FixedPattern& pattern, const std::vector<const std::vector<FixedValues>*>& fixed);
  template <int B>
  void add_segment(int w, double duration, const FixedPattern& pattern, solvers::BlockTridiagonal& reduced);
  void assemble(const std::vector<double>& durations, const FixedPattern& pattern,
                solvers::BlockTridiagonal& reduced);
  void expand();  // z's free entries from the reduced solution
  void recover(const std::vector<double>& durations, Eigen::MatrixXd& coefficients) const;
  template <int B>
  double scaled_residual(const std::vector<double>& durations, double matrix_norm,
                         const std::vector<double>& rhs_norms) const;

  static constexpr int kLargestBlock = 16;  // b = k + 1 ≤ 16: LegendreBasis has n ≤ 32, n ≥ 2k + 2
  UnitTables tables_;
  // The reduced system over z's free entries (f × f blocks, one per knot), factored in place;
  // its storage is taken back for the next solve.
  solvers::BlockTridiagonalCholesky factor_;
  std::vector<int> free_orders_;   // per knot, f slots: the free order there, or −1
  Eigen::MatrixXd reduced_rhs_;    // F over the free entries, (m + 1)·f × columns; then their solution
  std::vector<double> rhs_norms_;  // ‖F‖∞ per column, for the residual
  Eigen::MatrixXd solution_;       // z: (m + 1)·b × columns
  std::vector<double> durations_;  // of the last solve
  std::string message_;
  double residual_ = 0.0;
  int conditions_ = 0;
};

}  // namespace snapplan::planner
