#pragma once
// Equality-constrained convex QP solved directly through its KKT system.
//
// Problem (EQP), for one or several right-hand sides (g, b) sharing H and A:
//
//   minimise    ½ xᵀ H x + gᵀ x          H ∈ ℝⁿˣⁿ symmetric positive semidefinite
//   subject to  A x = b                  A ∈ ℝᵐˣⁿ
//
// Optimality (KKT):   [ H  Aᵀ ] [ x ]   [ −g ]
//                     [ A  0  ] [ λ ] = [  b ]          (K)
//
// Method. K is indefinite and, when H is only semidefinite, has zero diagonal entries, so
// an LDLᵀ without pivoting may break down. We factor instead the quasi-definite matrix
//
//   K_reg = [ H + δI   Aᵀ  ]
//           [ A       −εI  ]
//
// which has an LDLᵀ factorisation for every symmetric ordering (Vanderbei 1995), so the
// fill-reducing AMD ordering can be used unchanged. The small δ, ε perturb the answer;
// iterative refinement against the exact K removes the perturbation to machine precision
// (the approach of OSQP and QDLDL). The factorisation is SuiteSparse's LDL with AMD; its
// symbolic analysis is kept and reused while the sparsity pattern of K does not change.
// For banded problems (piecewise polynomials) the cost is linear in the number of pieces.
//
// Preconditions for a unique answer: A has full row rank and H is positive definite on the
// null space of A. A rank-deficient but consistent A still gives a correct x. When the
// constraints are contradictory, refinement cannot reduce the residual and the status is
// kSingular. When H is singular on null(A), the minimiser is not unique and the solver
// returns one of them: callers that need uniqueness must check it structurally (the
// planner does, see planner/validation.h).
#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include <string>
#include <string_view>
#include <vector>

namespace snapplan::solvers {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

enum class EqualityQpStatus {
  kNotRun,            // solve() was not called
  kOptimal,           // KKT residuals below tolerance
  kSingular,          // refinement stagnated: contradictory constraints (or K singular)
  kNumericalFailure,  // zero pivot or non-finite numbers in the factorisation
};
std::string_view to_string(EqualityQpStatus status);

struct EqualityQpOptions {
  // δ, ε: small enough that refinement converges in 1–3 steps on well-scaled problems,
  // large enough that LDLᵀ pivots stay far from zero (measured on min-snap KKT systems).
  double primal_regularization = 1e-8;  // δ
  double dual_regularization = 1e-8;    // ε
  int max_refinement_steps = 30;
  // Refinement stops once both blocks' residuals are below tolerance relative to the terms
  // that make them up (stationarity: 1 + ‖g‖ + ‖H‖‖x‖ + ‖A‖‖λ‖; feasibility:
  // 1 + ‖b‖ + ‖A‖‖x‖, all ∞-norms): a backward-error test, independent of units.
  double tolerance = 1e-14;
  // A solution whose scaled residual stagnates above this is reported as kSingular.
  double acceptable_tolerance = 1e-9;

  bool valid(std::string* why) const;
};

struct EqualityQpResult {
  EqualityQpStatus status = EqualityQpStatus::kNotRun;
  std::string message = "solve was not called";
  Eigen::MatrixXd primal;       // n × r, one column per right-hand side
  Eigen::MatrixXd multipliers;  // m × r, with H x + g + Aᵀ λ = 0
  double stationarity_residual = 0.0;  // max over columns of ‖H x + g + Aᵀ λ‖∞
  double feasibility_residual = 0.0;   // max over columns of ‖A x − b‖∞
  int refinement_steps = 0;            // the most any column needed
  long factor_nonzeros = 0;            // nonzeros of L
  bool reused_analysis = false;        // symbolic analysis came from a previous solve

  bool optimal() const { return status == EqualityQpStatus::kOptimal; }
  std::string brief() const;
};

// Keeps the symbolic analysis of the last pattern, so repeated solves of one structure
// (the axes of a trajectory, segment-time iterations) pay only the numeric factorisation.
class EqualityQpSolver {
 public:
  explicit EqualityQpSolver(EqualityQpOptions options = {});

  // hessian: n × n, both triangles stored. constraint_matrix: m × n.
  // linear_costs: n × r (g per column); constraint_values: m × r (b per column).
  // Throws std::invalid_argument on inconsistent dimensions or invalid options.
  EqualityQpResult solve(const SparseMatrix& hessian, const SparseMatrix& constraint_matrix,
                         const Eigen::MatrixXd& linear_costs,
                         const Eigen::MatrixXd& constraint_values);

 private:
  struct Analysis {
    std::vector<int> column_starts;  // pattern of K_reg, to detect a change
    std::vector<int> row_indices;
    std::vector<int> permutation, inverse_permutation;
    std::vector<int> factor_column_starts, elimination_parent, factor_column_counts;
  };
  void analyse(const SparseMatrix& kkt);

  EqualityQpOptions options_;
  Analysis analysis_;
  bool analysed_ = false;
};

}  // namespace snapplan::solvers
