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
// Method.
// 0. Equilibration. K is scaled symmetrically (Ruiz: rows and columns to unit ∞-norm, by
//    powers of two so that the scaled problem is exact), so that the fixed regularisation
//    below is small against every entry even when the data span many decades (segments of
//    very different durations). x and λ are scaled back and the residuals reported are
//    those of the original system.
// 1. Diagonal elimination. Variables e whose Hessian column holds only a positive diagonal
//    entry D_e (the Legendre coefficients of a min-snap problem, §7.2.2) are eliminated
//    exactly: x_E = −D⁻¹(g_E + A_Eᵀ λ). What remains is the reduced KKT system
//
//      [ H_RR   A_Rᵀ ] [ x_R ]   [ −g_R             ]
//      [ A_R    −S   ] [ λ   ] = [ b + A_E D⁻¹ g_E  ],     S = A_E D⁻¹ A_Eᵀ,        (R)
//
//    which for piecewise polynomials is a third of the size of (K).
// 2. (R) is indefinite and has zero diagonal entries (variables without cost, constraints
//    that touch no eliminated variable), so we factor the quasi-definite matrix
//    (R) + diag(δI, −εI), which has an LDLᵀ factorisation for every symmetric ordering
//    (Vanderbei 1995), with SuiteSparse's LDL; its symbolic analysis is kept and reused
//    while the pattern does not change.
// 3. Iterative refinement against the original (K) — residuals from H and A themselves, in
//    extended precision, corrections through the factor of (R) — removes the effect of δ, ε
//    and of rounding in S (the approach of OSQP and QDLDL, applied to the unreduced system,
//    with Wilkinson's extended residuals for forward accuracy on ill-conditioned systems).
//    It converges when δ‖K⁻¹‖ < 1; if it stagnates, the factorisation is repeated with δ, ε
//    100 and 10⁴ times smaller before kSingular is reported. A zero pivot (an equality
//    given twice that alone pins a variable without cost makes (R) singular in exact
//    arithmetic) repeats it with them 100 and 10⁴ times larger instead.
// Orderings: AMD (general), or `kBanded` for chain-structured problems (each constraint is
// placed just before the last variable it involves), which costs nothing to compute and
// gives a banded factor: the cost is then linear in the length of the chain.
//
// Preconditions for a unique answer: A has full row rank and H is positive definite on the
// null space of A. A rank-deficient but consistent A still gives a correct x. When the
// constraints are contradictory, refinement cannot reduce the residual and the status is
// kSingular. When H is singular on null(A), the minimiser is not unique and the solver
// returns one of them: callers that need uniqueness must check it structurally (the
// planner does, in planner::validate).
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

enum class KktOrdering {
  kAmd,     // approximate minimum degree: any sparsity pattern
  kBanded,  // variables in their order, each constraint just before its last variable
};

struct EqualityQpOptions {
  KktOrdering ordering = KktOrdering::kAmd;
  // δ, ε: small enough that one refinement step reaches machine precision on min-snap
  // problems with the banded order, large enough that LDLᵀ stays stable (measured: 1e-12
  // still passes the test suite, 1e-8 needs 2–3 steps).
  double primal_regularization = 1e-10;  // δ
  double dual_regularization = 1e-10;    // ε
  int max_refinement_steps = 30;
  // Refinement (on the equilibrated system) stops once the stationarity residual is below
  // tolerance relative to 1 + ‖g‖ + ‖H‖‖x‖ + ‖A‖‖λ‖ and the feasibility residual below
  // tolerance relative to 1 + ‖b‖ (∞-norms). Feasibility is held to the data alone: ‖A‖‖x‖
  // can be large through cancellation and must not excuse an unmet equality.
  double tolerance = 1e-14;
  // A solution whose scaled residual stagnates above this is reported as kSingular.
  double acceptable_tolerance = 1e-9;

  bool valid(std::string* why) const;
};

struct EqualityQpResult {
  EqualityQpStatus status = EqualityQpStatus::kNotRun;
  std::string message = "solve was not called";
  Eigen::MatrixXd primal;              // n × r, one column per right-hand side
  Eigen::MatrixXd multipliers;         // m × r, with H x + g + Aᵀ λ = 0
  double stationarity_residual = 0.0;  // max over columns of ‖H x + g + Aᵀ λ‖∞
  double feasibility_residual = 0.0;   // max over columns of ‖A x − b‖∞
  int refinement_steps = 0;            // the most any column needed
  int eliminated_variables = 0;        // by the diagonal elimination
  long factor_nonzeros = 0;            // nonzeros of L
  int factorizations = 0;              // 1, or up to 5 when refinement needed other δ, ε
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
  // Throws std::invalid_argument on inconsistent dimensions.
  EqualityQpResult solve(const SparseMatrix& hessian, const SparseMatrix& constraint_matrix,
                         const Eigen::MatrixXd& linear_costs, const Eigen::MatrixXd& constraint_values);

  // After a solve() that ended kOptimal: the solution (x, λ) for another right-hand side
  // (g, b) of the same H and A, through the factorisation that solve() made, refinement
  // included — what a range-space active-set method needs at every step (two or three
  // triangular solves and residuals, no factorisation). Returns the scaled KKT residual
  // reached (≤ acceptable_tolerance: converged; non-finite: a breakdown). Refinement stops
  // at `tolerance` (the options' by default): a caller whose answer is corrected later may
  // take a looser one and save the refinement steps.
  double solve_again(const Eigen::Ref<const Eigen::VectorXd>& linear_cost,
                     const Eigen::Ref<const Eigen::VectorXd>& constraint_values, Eigen::VectorXd& primal,
                     Eigen::VectorXd& multipliers, double tolerance);

 private:
  struct Analysis {
    std::vector<int> column_starts;  // pattern of the regularised reduced matrix
    std::vector<int> row_indices;
    std::vector<int> permutation, inverse_permutation;
    std::vector<int> factor_column_starts, elimination_parent, factor_column_counts;
  };
  // The method on an equilibrated problem (see the header's step 0).
  EqualityQpResult solve_equilibrated(const SparseMatrix& hessian, const SparseMatrix& constraint_matrix,
                                      const Eigen::MatrixXd& linear_costs,
                                      const Eigen::MatrixXd& constraint_values, double delta, double epsilon);
  // Orders (AMD when permutation is empty) and runs the symbolic LDL on analysis_'s pattern.
  void analyse(int size, std::vector<int> permutation);
  // The steps of solve_equilibrated (the header's steps 1–4), each on workspace_; `kept`
  // counts the variables R that stay in the reduced matrix.
  int split_variables(const SparseMatrix& hessian);
  void assemble_reduced(const SparseMatrix& hessian, const SparseMatrix& constraint_matrix, int kept,
                        double delta, double epsilon);
  void assemble_constraint_columns(const SparseMatrix& constraint_matrix, int kept, double epsilon);
  bool reuse_or_analyse(const SparseMatrix& constraint_matrix, int kept);
  int factorize(int size);
  void solve_regularised(Eigen::VectorXd& v);
  void update_residual(const SparseMatrix& hessian, const SparseMatrix& constraint_matrix,
                       const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::VectorXd>& b,
                       bool extended);
  void apply_correction(const SparseMatrix& constraint_matrix, int kept);
  struct Norms {
    double hessian, constraints;  // ‖H‖∞, ‖A‖∞
  };
  struct Refinement {
    int steps = 0;  // the solve and the refinement steps after it
    double scaled_residual = 0.0;
  };
  Refinement refine(const SparseMatrix& hessian, const SparseMatrix& constraint_matrix,
                    const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::VectorXd>& b,
                    int kept, const Norms& norms, double tolerance);

  // Buffers of one solve, kept so that repeated solves of similar size do not allocate.
  struct Workspace {
    std::vector<int> kept, eliminated, reduced_index;
    std::vector<double> inverse_diagonal;
    SparseMatrix transposed;
    std::vector<int> starts, rows;  // the regularised reduced matrix, compressed columns
    std::vector<double> values;
    std::vector<std::pair<int, double>> column;
    std::vector<double> accumulator;
    std::vector<char> touched;
    std::vector<int> touched_rows;
    std::vector<int> factor_rows, pattern, flag;
    std::vector<double> factor_values, diagonal, work, permuted;
    Eigen::VectorXd x, lambda, residual_x, residual_lambda, correction;
    Eigen::VectorXd variable_scale, constraint_scale;
    Eigen::VectorXd scaled_cost, scaled_values;  // solve_again's right-hand side
    std::vector<long double> extended_residual;
  };

  // The equilibrated problem of the last solve() and what its factor was made from, for
  // solve_again().
  struct Factored {
    SparseMatrix hessian, constraints;
    int kept = 0;
    Norms norms{};
    bool usable = false;
  };

  EqualityQpOptions options_;
  Factored factored_;
  Analysis analysis_;
  bool zero_pivot_ = false;  // the last factorisation met one
  Workspace workspace_;
  bool analysed_ = false;
};

}  // namespace snapplan::solvers
