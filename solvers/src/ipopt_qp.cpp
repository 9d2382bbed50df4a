#include "snapplan/solvers/ipopt_qp.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <mutex>
#include <stdexcept>

namespace snapplan::solvers {

bool IpoptQpOptions::valid(std::string* why) const {
  if (!(tolerance > 0.0) || max_iterations < 1) {
    if (why) *why = "tolerance must be positive and max_iterations at least 1";
    return false;
  }
  return true;
}

namespace {

using Ipopt::Index;
using Ipopt::Number;

// g(x) = [A_eq x; A_in x] with bounds [b_eq, b_eq] and (−∞, b_in]; the Jacobian's and the
// lower triangle of H's nonzeros as the Hessian of the Lagrangian (the constraints are linear).
class QpNlp : public Ipopt::TNLP {
 public:
  QpNlp(const SparseQp& qp, QpResult& result) : qp_(qp), result_(result) {
    const int n = qp.variables();
    std::vector<Eigen::Triplet<double, int>> entries;
    for (const SparseMatrix* block : {&qp.equality_matrix, &qp.inequality_matrix}) {
      const int offset = block == &qp.equality_matrix ? 0 : static_cast<int>(qp.equality_matrix.rows());
      for (int col = 0; col < block->outerSize(); ++col)
        for (SparseMatrix::InnerIterator it(*block, col); it; ++it)
          entries.emplace_back(offset + static_cast<int>(it.row()), col, it.value());
    }
    constraints_.resize(qp.equality_matrix.rows() + qp.inequality_matrix.rows(), n);
    constraints_.setFromTriplets(entries.begin(), entries.end());
    constraints_.makeCompressed();
    lower_hessian_ = qp.hessian.triangularView<Eigen::Lower>();
    lower_hessian_.makeCompressed();
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = qp_.variables();
    m = static_cast<Index>(constraints_.rows());
    nnz_jac_g = static_cast<Index>(constraints_.nonZeros());
    nnz_h_lag = static_cast<Index>(lower_hessian_.nonZeros());
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -2e19;
      x_u[i] = 2e19;
    }
    const Index equalities = static_cast<Index>(qp_.equality_matrix.rows());
    for (Index r = 0; r < m; ++r) {
      if (r < equalities) {
        g_l[r] = g_u[r] = qp_.equality_values[r];
      } else {
        g_l[r] = -2e19;
        g_u[r] = qp_.inequality_values[r - equalities];
      }
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = 0.0;
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& value) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    value = 0.5 * v.dot(qp_.hessian * v) + qp_.linear_cost.dot(v);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* gradient) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    Eigen::Map<Eigen::VectorXd>(gradient, n) = qp_.hessian * v + qp_.linear_cost;
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    Eigen::Map<Eigen::VectorXd>(g, m) = constraints_ * Eigen::Map<const Eigen::VectorXd>(x, n);
    return true;
  }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    copy_entries(constraints_, 1.0, rows, cols, values);
    return true;
  }
  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index, Index* rows,
              Index* cols, Number* values) override {
    copy_entries(lower_hessian_, obj_factor, rows, cols, values);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index m,
                         const Number*, const Number* lambda, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    const Index equalities = static_cast<Index>(qp_.equality_matrix.rows());
    result_.primal = Eigen::Map<const Eigen::VectorXd>(x, n);
    result_.equality_multipliers = Eigen::Map<const Eigen::VectorXd>(lambda, equalities);
    result_.inequality_multipliers = Eigen::Map<const Eigen::VectorXd>(lambda + equalities, m - equalities);
  }

 private:
  // The structure on the first call (values == nullptr), the values after.
  static void copy_entries(const SparseMatrix& matrix, double factor, Index* rows, Index* cols,
                           Number* values) {
    Index k = 0;
    for (int col = 0; col < matrix.outerSize(); ++col)
      for (SparseMatrix::InnerIterator it(matrix, col); it; ++it, ++k) {
        if (values) {
          values[k] = factor * it.value();
        } else {
          rows[k] = static_cast<Index>(it.row());
          cols[k] = col;
        }
      }
  }

  const SparseQp& qp_;
  QpResult& result_;
  SparseMatrix constraints_;
  SparseMatrix lower_hessian_;
};

std::mutex& ipopt_mutex() {
  static std::mutex mutex;
  return mutex;
}

// What an Ipopt failure means for a convex QP, with Ipopt's status number (IpReturnCodes.h),
// so that a user reads the likely cause instead of a bare code.
std::string failure_meaning(Ipopt::ApplicationReturnStatus status) {
  const std::string code = " (Ipopt status " + std::to_string(static_cast<int>(status)) + ")";
  switch (status) {
    case Ipopt::Restoration_Failed:
      return "Ipopt could not regain feasibility: the inequalities are probably infeasible or "
             "degenerate (nearly parallel or redundant rows)" +
             code;
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Ipopt's steps became too small to make progress: the QP is badly scaled or "
             "nearly degenerate" +
             code;
    case Ipopt::Diverging_Iterates:
      return "Ipopt's iterates diverged: the QP is probably unbounded below" + code;
    case Ipopt::Error_In_Step_Computation:
      return "Ipopt could not compute a Newton step: the KKT system is singular (e.g. "
             "dependent equalities)" +
             code;
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "the QP has more equalities than variables" + code;
    case Ipopt::Invalid_Number_Detected:
      return "Ipopt met a NaN or an infinity in the QP's data" + code;
    case Ipopt::Insufficient_Memory:
      return "Ipopt ran out of memory" + code;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Ipopt reached its time limit" + code;
    default:
      return "Ipopt failed" + code;
  }
}

}  // namespace

QpResult solve_with_ipopt(const DenseQp& problem, const IpoptQpOptions& options) {
  const std::string reason = problem.invalid_reason();
  if (!reason.empty()) throw std::invalid_argument("solve_with_ipopt: " + reason);
  const int n = problem.variables();
  auto sparse = [n](const Eigen::MatrixXd& m) {
    SparseMatrix s = m.rows() > 0 ? SparseMatrix(m.sparseView()) : SparseMatrix(0, n);
    s.makeCompressed();
    return s;
  };
  return solve_with_ipopt(
      SparseQp{sparse(problem.hessian), problem.linear_cost, sparse(problem.equality_matrix),
               problem.equality_values, sparse(problem.inequality_matrix), problem.inequality_values},
      options);
}

QpResult solve_with_ipopt(const SparseQp& problem, const IpoptQpOptions& options) {
  const std::string reason = problem.invalid_reason();
  if (!reason.empty()) throw std::invalid_argument("solve_with_ipopt: " + reason);
  std::string why;
  if (!options.valid(&why)) throw std::invalid_argument("IpoptQpOptions: " + why);

  QpResult result;
  Ipopt::ApplicationReturnStatus status;
  {
    std::lock_guard lock(ipopt_mutex());
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetNumericValue("tol", options.tolerance);
    app->Options()->SetIntegerValue("max_iter", options.max_iterations);
    app->Options()->SetStringValue("hessian_constant", "yes");
    app->Options()->SetStringValue("jac_c_constant", "yes");
    app->Options()->SetStringValue("jac_d_constant", "yes");
    app->Options()->SetStringValue("mu_strategy", "adaptive");
    if (app->Initialize() != Ipopt::Solve_Succeeded) {
      result.status = QpStatus::kNumericalFailure;
      result.message = "Ipopt failed to initialise";
      return result;
    }
    Ipopt::SmartPtr<Ipopt::TNLP> nlp = new QpNlp(problem, result);
    status = app->OptimizeTNLP(nlp);
    if (Ipopt::IsValid(app->Statistics())) result.iterations = app->Statistics()->IterationCount();
  }
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      result.status = QpStatus::kOptimal;
      result.message = "Ipopt converged";
      break;
    case Ipopt::Infeasible_Problem_Detected:
      result.status = QpStatus::kInfeasible;
      result.message = "Ipopt detected local infeasibility";
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      result.status = QpStatus::kIterationLimit;
      result.message = "Ipopt reached its iteration limit";
      break;
    default:
      result.status = QpStatus::kNumericalFailure;
      result.message = failure_meaning(status);
  }
  if (result.primal.size() != problem.variables()) return result;
  const Eigen::VectorXd& x = result.primal;
  result.objective = 0.5 * x.dot(problem.hessian * x) + problem.linear_cost.dot(x);
  Eigen::VectorXd gradient = problem.hessian * x + problem.linear_cost;
  if (problem.equality_matrix.rows() > 0) {
    gradient += problem.equality_matrix.transpose() * result.equality_multipliers;
    result.primal_residual =
        (problem.equality_matrix * x - problem.equality_values).lpNorm<Eigen::Infinity>();
  }
  if (problem.inequality_matrix.rows() > 0) {
    gradient += problem.inequality_matrix.transpose() * result.inequality_multipliers;
    const Eigen::VectorXd violation = problem.inequality_matrix * x - problem.inequality_values;
    result.primal_residual = std::max(result.primal_residual, violation.maxCoeff());
    result.complementarity_residual =
        (result.inequality_multipliers.array() * violation.array()).abs().maxCoeff();
    for (int i = 0; i < result.inequality_multipliers.size(); ++i)
      if (result.inequality_multipliers[i] > 1e-8) result.active_set.push_back(i);
  }
  result.primal_residual = std::max(result.primal_residual, 0.0);
  result.stationarity_residual = gradient.size() > 0 ? gradient.lpNorm<Eigen::Infinity>() : 0.0;
  return result;
}

}  // namespace snapplan::solvers
