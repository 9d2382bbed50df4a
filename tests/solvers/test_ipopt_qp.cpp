// Ipopt as an independent second solver of the same QPs: it agrees with our dual
// active-set method on cost (1e-6 relative) and solution (1e-5), and detects infeasibility.
#include "qp_examples.h"
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/ipopt_qp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace snapplan::solvers {
namespace {

TEST(IpoptQp, AgreesWithDualActiveSetOnRandomProblems) {
  std::mt19937 rng(2011);
  int active = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const DenseQp qp = testing::random_feasible_qp(10, 3, 15, 0, rng);
    DualActiveSetQp ours;
    const QpResult a = ours.solve(qp);
    const QpResult b = solve_with_ipopt(qp);
    ASSERT_TRUE(a.optimal()) << a.brief();
    ASSERT_TRUE(b.optimal()) << b.brief();
    active += static_cast<int>(a.active_set.size());
    EXPECT_NEAR(a.objective, b.objective, 1e-6 * (1.0 + std::abs(a.objective))) << trial;
    EXPECT_LT((a.primal - b.primal).lpNorm<Eigen::Infinity>(),
              1e-5 * (1.0 + a.primal.lpNorm<Eigen::Infinity>()))
        << trial;
    EXPECT_LT(a.stationarity_residual, 1e-9);
  }
  EXPECT_GT(active, 40);  // the family binds constraints: more than one active per problem
}

// x₀ ≤ −1 and x₀ ≥ 1: both solvers say infeasible, and no point Ipopt ends at can violate
// the bounds by less than 1 (the best compromise, x₀ = 0, misses each by exactly 1).
TEST(IpoptQp, ReportsInfeasibility) {
  const DenseQp qp = testing::contradictory_bounds_qp();
  const QpResult ipopt = solve_with_ipopt(qp);
  EXPECT_EQ(ipopt.status, QpStatus::kInfeasible);
  EXPECT_FALSE(ipopt.optimal());
  EXPECT_EQ(ipopt.message, "Ipopt detected local infeasibility");
  ASSERT_EQ(ipopt.primal.size(), 2);
  EXPECT_GE(std::max(ipopt.primal[0] + 1.0, 1.0 - ipopt.primal[0]), 1.0 - 1e-9);
  DualActiveSetQp ours;
  EXPECT_EQ(ours.solve(qp).status, QpStatus::kInfeasible);
}

// A failure says what it means, not only Ipopt's number: two equalities on one variable
// leave Ipopt no degree of freedom (its status −10), which it refuses before iterating.
TEST(IpoptQp, NamesWhatAFailureMeans) {
  DenseQp qp;
  qp.hessian = Eigen::MatrixXd::Identity(1, 1);
  qp.linear_cost = Eigen::VectorXd::Zero(1);
  qp.equality_matrix = Eigen::MatrixXd::Ones(2, 1);
  qp.equality_values = Eigen::VectorXd::Ones(2);
  qp.inequality_matrix = Eigen::MatrixXd::Zero(0, 1);
  qp.inequality_values = Eigen::VectorXd::Zero(0);
  const QpResult ipopt = solve_with_ipopt(qp);
  EXPECT_EQ(ipopt.status, QpStatus::kNumericalFailure);
  EXPECT_EQ(ipopt.message, "the QP has more equalities than variables (Ipopt status -10)");
}

}  // namespace
}  // namespace snapplan::solvers
