#pragma once
// Dense convex QP with equalities and inequalities, by the dual active-set method of
// Goldfarb and Idnani (1983), the family of quadprog and of the branch-and-bound node solver
// of the obstacle work.
//
// Problem (QP):
//
//   minimise    ½ xᵀ H x + gᵀ x            H ∈ ℝⁿˣⁿ symmetric positive semidefinite
//   subject to  A_eq x  = b_eq             (m_e rows)
//               A_in x ≤ b_in              (m_i rows)
//
// 1. Equalities are eliminated, not regularised: with A_eqᵀ = [Q₁ Q₂] [R; 0] (Householder
//    QR), x = x₀ + Q₂ y, x₀ = Q₁ R⁻ᵀ b_eq. The reduced Hessian G = Q₂ᵀ H Q₂ is positive
//    definite exactly when H is positive definite on null(A_eq) — which is what makes the
//    minimiser unique. (Regularising H instead would move the optimum; for the Legendre
//    basis the only zero-cost directions are the k_r monomials per segment, which the
//    keyframe and continuity equalities pin down, so elimination loses nothing.)
// 2. On y, the inequalities read N y ≥ c with N = −A_in Q₂, c = −(b_in − A_in x₀). The dual
//    method starts at the unconstrained minimum and adds violated constraints one at a time,
//    keeping the dual variables feasible (u ≥ 0) and the primal objective increasing; it
//    drops a constraint when a partial step makes its multiplier zero. The active set is
//    factored as J = L⁻ᵀQ, R (G = LLᵀ), updated by Givens rotations (O(n²) per change).
//    Because every iterate is dual feasible, adding constraints to a solved problem keeps
//    the current point a valid start: solve() → add_inequalities() → resume().
// 3. Infeasibility is proved when a violated constraint cannot be satisfied by any step
//    (primal and dual directions both zero): that constraint and the active set at that
//    moment are reported.
//
// Multipliers: H x + g + A_eqᵀ λ + A_inᵀ μ = 0, μ ≥ 0, μᵢ (A_in x − b_in)ᵢ = 0.
#include <Eigen/Dense>

#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace snapplan::solvers {

struct DenseQp {
  Eigen::MatrixXd hessian;            // n × n
  Eigen::VectorXd linear_cost;        // n
  Eigen::MatrixXd equality_matrix;    // m_e × n (may have 0 rows)
  Eigen::VectorXd equality_values;    // m_e
  Eigen::MatrixXd inequality_matrix;  // m_i × n (may have 0 rows)
  Eigen::VectorXd inequality_values;  // m_i

  int variables() const { return static_cast<int>(hessian.rows()); }
  // Empty when the dimensions agree and every number is finite; otherwise the reason.
  std::string invalid_reason() const;
};

// Enum values travel (plan files, DDS): they only grow at the end.
enum class QpStatus {
  kNotRun,            // solve() was not called
  kOptimal,           // KKT conditions hold to tolerance
  kInfeasible,        // no x satisfies the constraints: see infeasible_constraint
  kIterationLimit,    // stopped after max_iterations active-set changes
  kNumericalFailure,  // reduced Hessian not positive definite, or a breakdown
  kObjectiveLimit,    // a lower bound on the optimum passed DualActiveSetOptions::objective_limit
};
std::string_view to_string(QpStatus status);

struct DualActiveSetOptions {
  int max_iterations = 10000;  // active-set changes (additions and drops)
  // A constraint counts as violated when (A_in x − b_in)ᵢ > tolerance · (1 + |b_in,i|), rows
  // being scaled to unit norm first.
  double feasibility_tolerance = 1e-10;
  // Stop with kObjectiveLimit once a lower bound on the optimum exceeds this. After every
  // full step the iterate minimises the objective subject to a subset of the constraints,
  // so its objective bounds the optimum from below and never decreases: branch and bound
  // prunes a node by its incumbent before the node's QP is finished.
  double objective_limit = std::numeric_limits<double>::infinity();
  bool valid(std::string* why) const;
};

struct QpResult {
  QpStatus status = QpStatus::kNotRun;
  std::string message = "solve was not called";
  Eigen::VectorXd primal;                  // x
  Eigen::VectorXd equality_multipliers;    // λ
  Eigen::VectorXd inequality_multipliers;  // μ ≥ 0, zero off the active set
  std::vector<int> active_set;             // indices into the inequalities, in order of addition
  int iterations = 0;                      // active-set changes in this call
  double objective = 0.0;                  // ½ xᵀHx + gᵀx
  double stationarity_residual = 0.0;      // ‖H x + g + A_eqᵀ λ + A_inᵀ μ‖∞
  double primal_residual = 0.0;            // max(‖A_eq x − b_eq‖∞, max(A_in x − b_in)⁺)
  double complementarity_residual = 0.0;   // max |μᵢ (A_in x − b_in)ᵢ|
  int infeasible_constraint = -1;          // kInfeasible: the inequality that proved it
                                           // (-1: the equalities themselves conflict)

  bool optimal() const { return status == QpStatus::kOptimal; }
  std::string brief() const;
};

class DualActiveSetQp {
 public:
  explicit DualActiveSetQp(DualActiveSetOptions options = {});

  // Solves from the unconstrained minimum, or — with a guess of the active set — from the
  // minimum on that set (constraints with negative multipliers are released first): from
  // the optimal active set this takes zero iterations. Throws std::invalid_argument when
  // problem.invalid_reason() is not empty.
  QpResult solve(const DenseQp& problem, const std::vector<int>& active_set_guess = {});

  // Appends inequalities A x ≤ b to the last problem and continues from its current point
  // and active set (dual feasible by construction): what branch and bound needs.
  void add_inequalities(const Eigen::MatrixXd& rows, const Eigen::VectorXd& values);
  QpResult resume();

  // The problem last given to solve() (without rows added since) with `rows`, `values`
  // appended, started from a guess of the active set (indices into the combined
  // inequalities). The equality elimination and the reduced Hessian's factorisation are
  // reused, so a branch-and-bound node pays for its new rows and active-set changes only.
  QpResult solve_with(const Eigen::MatrixXd& rows, const Eigen::VectorXd& values,
                      const std::vector<int>& active_set_guess);

  void set_objective_limit(double limit) { options_.objective_limit = limit; }

  const DenseQp& problem() const { return problem_; }

 private:
  void set_up(const DenseQp& problem);
  // Back to the unconstrained minimum, then onto the guessed active set (releasing guesses
  // with negative multipliers).
  void start_from(const std::vector<int>& active_set_guess);
  void append_reduced_inequalities(const Eigen::MatrixXd& rows, const Eigen::VectorXd& values);
  // y and u: the minimum on the active set taken as equalities, and its multipliers.
  void solve_on_active_set();
  bool add_to_active_set(int constraint);
  void drop_from_active_set(int position);
  QpResult iterate();
  // Step 1: the inactive constraint violated most (by slack relative to 1 + |offset|), −1 when
  // none is; `empty_row` gets a violated row that has no variables left (−1 when none).
  int most_violated(const std::vector<char>& is_active, int& empty_row) const;
  // Step 2: partial (dual) and full steps towards satisfying p; nullopt once p is active, or
  // the result that ends the solve (infeasible, iteration or objective limit, failure).
  std::optional<QpResult> add_violated(int p);
  QpResult finish(QpStatus status, std::string message);

  DualActiveSetOptions options_;
  DenseQp problem_;
  // Reduced problem in y (see 1–2 above).
  Eigen::MatrixXd null_basis_;       // Q₂, n × n_y
  Eigen::VectorXd particular_;       // x₀
  Eigen::MatrixXd range_basis_;      // Q₁, n × rank(A_eq)
  Eigen::MatrixXd equality_r_;       // R₁₁, rank × rank (upper triangular)
  std::vector<int> equality_order_;  // column pivoting of A_eqᵀ: basic constraints first
  Eigen::MatrixXd normals_;          // N, rows scaled to unit norm (m_i × n_y)
  Eigen::VectorXd offsets_;          // c, scaled alike
  Eigen::VectorXd row_scales_;       // the scale of each inequality row
  Eigen::VectorXd reduced_linear_;   // Q₂ᵀ(H x₀ + g)
  Eigen::MatrixXd cholesky_;         // L, G = L Lᵀ
  // Active-set factorisation and iterate.
  Eigen::MatrixXd j_;            // J = L⁻ᵀ Q, n_y × n_y
  Eigen::MatrixXd r_;            // R (upper triangular, first q columns used)
  std::vector<int> active_;      // active constraints, in order
  Eigen::VectorXd multipliers_;  // u, one per active constraint
  Eigen::VectorXd y_;
  Eigen::MatrixXd initial_j_;        // L⁻ᵀ, to restart without a triangular solve
  Eigen::VectorXd initial_y_;        // the unconstrained minimum
  double objective_constant_ = 0.0;  // ½ x₀ᵀ H x₀ + gᵀ x₀: objective = this + ½‖Lᵀy‖² + dᵀy
  int base_inequalities_ = 0;        // rows given to solve()
  int iterations_ = 0;
  bool ready_ = false;                          // a problem has been set up
  QpStatus setup_status_ = QpStatus::kOptimal;  // kInfeasible / kNumericalFailure from set-up
  std::string setup_message_;
};

namespace detail {

// The objective and KKT residuals of a result at its primal and multipliers, for either form
// of the problem (DenseQp, SparseQp): what both active-set methods report.
template <typename Qp>
void fill_residuals(const Qp& qp, QpResult& result) {
  const Eigen::VectorXd& x = result.primal;
  Eigen::VectorXd gradient = qp.hessian * x + qp.linear_cost;
  if (qp.equality_matrix.rows() > 0) gradient += qp.equality_matrix.transpose() * result.equality_multipliers;
  if (qp.inequality_matrix.rows() > 0)
    gradient += qp.inequality_matrix.transpose() * result.inequality_multipliers;
  result.objective = 0.5 * x.dot(qp.hessian * x) + qp.linear_cost.dot(x);
  result.stationarity_residual = gradient.size() > 0 ? gradient.template lpNorm<Eigen::Infinity>() : 0.0;
  result.primal_residual = 0.0;
  if (qp.equality_matrix.rows() > 0)
    result.primal_residual = (qp.equality_matrix * x - qp.equality_values).template lpNorm<Eigen::Infinity>();
  result.complementarity_residual = 0.0;
  if (qp.inequality_matrix.rows() > 0) {
    const Eigen::VectorXd violation = qp.inequality_matrix * x - qp.inequality_values;
    result.primal_residual = std::max(result.primal_residual, violation.maxCoeff());
    result.complementarity_residual =
        (result.inequality_multipliers.array() * violation.array()).abs().maxCoeff();
  }
  result.primal_residual = std::max(result.primal_residual, 0.0);
}

// The dual method's partial step t₁ = min over r_j > 0 of u_j / r_j (the longest step along
// −r keeping the active multipliers u ≥ 0) and the row that blocks it (−1, t₁ = ∞: none).
// r_j counts as positive above rounding relative to |r|.
struct PartialStep {
  double length = std::numeric_limits<double>::infinity();
  int blocking = -1;
};
inline PartialStep partial_step(const Eigen::Ref<const Eigen::VectorXd>& multipliers,
                                const Eigen::Ref<const Eigen::VectorXd>& r) {
  PartialStep step;
  const double threshold = 1e3 * std::numeric_limits<double>::epsilon() * (1.0 + r.lpNorm<Eigen::Infinity>());
  for (Eigen::Index j = 0; j < r.size(); ++j)
    if (r[j] > threshold && multipliers[j] / r[j] < step.length) {
      step.length = multipliers[j] / r[j];
      step.blocking = static_cast<int>(j);
    }
  return step;
}

// `result` (an infeasible finish) naming row p as the one that cannot hold with the active set.
inline QpResult named_infeasible(QpResult result, int p) {
  result.infeasible_constraint = p;
  return result;
}
inline std::string cannot_hold(int p) {
  return "inequality " + std::to_string(p) + " cannot hold together with the active set";
}

}  // namespace detail

}  // namespace snapplan::solvers
