// Ipopt as an independent second solver of the same QPs: it agrees with our dual
// active-set method on cost (1e-6 relative) and solution (1e-5), and detects infeasibility.
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/ipopt_qp.h"

#include <gtest/gtest.h>

#include <random>

namespace snapplan::solvers {
namespace {

DenseQp random_qp(int n, int equalities, int inequalities, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  auto random = [&](int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
    return m;
  };
  DenseQp qp;
  const Eigen::MatrixXd root = random(n, n);
  qp.hessian = root * root.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  qp.linear_cost = random(n, 1);
  // Feasible by construction: a random point meets the equalities and, with a margin, the
  // inequalities; the unconstrained minimum is pushed away so that many of them bind.
  const Eigen::VectorXd feasible = random(n, 1);
  qp.equality_matrix = random(equalities, n);
  qp.equality_values = qp.equality_matrix * feasible;
  qp.inequality_matrix = random(inequalities, n);
  qp.inequality_values = qp.inequality_matrix * feasible + Eigen::VectorXd(random(inequalities, 1).array().abs() * 0.5);
  qp.linear_cost *= 10.0;
  return qp;
}

TEST(IpoptQp, AgreesWithDualActiveSetOnRandomProblems) {
  std::mt19937 rng(2011);
  int active = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const DenseQp qp = random_qp(10, 3, 15, rng);
    DualActiveSetQp ours;
    const QpResult a = ours.solve(qp);
    const QpResult b = solve_with_ipopt(qp);
    ASSERT_TRUE(a.optimal()) << a.brief();
    ASSERT_TRUE(b.optimal()) << b.brief();
    active += static_cast<int>(a.active_set.size());
    EXPECT_NEAR(a.objective, b.objective, 1e-6 * (1.0 + std::abs(a.objective))) << trial;
    EXPECT_LT((a.primal - b.primal).lpNorm<Eigen::Infinity>(), 1e-5 * (1.0 + a.primal.lpNorm<Eigen::Infinity>()))
        << trial;
    EXPECT_LT(a.stationarity_residual, 1e-9);
  }
  EXPECT_GT(active, 40);  // the family binds constraints: more than one active per problem
}

TEST(IpoptQp, ReportsInfeasibility) {
  DenseQp qp;
  qp.hessian = Eigen::MatrixXd::Identity(2, 2);
  qp.linear_cost = Eigen::VectorXd::Zero(2);
  qp.equality_matrix.resize(0, 2);
  qp.equality_values.resize(0);
  qp.inequality_matrix.resize(2, 2);
  qp.inequality_matrix << 1, 0, -1, 0;
  qp.inequality_values.resize(2);
  qp.inequality_values << -1, -1;
  EXPECT_EQ(solve_with_ipopt(qp).status, QpStatus::kInfeasible);
}

}  // namespace
}  // namespace snapplan::solvers
