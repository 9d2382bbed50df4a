// The range-space (sparse) dual active-set QP against brute-force enumeration of active
// sets, planted optima and the dense method; warm starts, limits and infeasibility.
#include "qp_examples.h"
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/sparse_dual_active_set_qp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

namespace snapplan::solvers {
namespace {

using testing::expect_kkt;
using testing::random_matrix;
using testing::sparse_form;

TEST(SparseDualActiveSetQp, MatchesEnumerationOfActiveSets) {
  testing::expect_enumeration_matches(
      [](const DenseQp& qp) { return SparseDualActiveSetQp().solve(sparse_form(qp)); });
}

// The planted optimum (testing::planted_optimum): x*, λ*, μ* and the active set are
// recovered; a warm start from that set takes no step, and a wrong guess is released.
TEST(SparseDualActiveSetQp, RecoversPlantedOptimumAndWarmStarts) {
  const testing::PlantedOptimum planted = testing::planted_optimum();
  const DenseQp& qp = planted.qp;
  const Eigen::VectorXd& x = planted.x;
  const SparseQp sparse = sparse_form(qp);
  SparseDualActiveSetQp solver;
  const QpResult result = solver.solve(sparse);
  testing::expect_planted(planted, result);
  const QpResult again = solver.solve(sparse, result.active_set);
  ASSERT_TRUE(again.optimal());
  EXPECT_EQ(again.iterations, 0);
  EXPECT_LT((again.primal - x).lpNorm<Eigen::Infinity>(), 1e-9);
  const QpResult wrong_guess = solver.solve(sparse, {0, 1, 2, 4, 6, 99, -1});
  ASSERT_TRUE(wrong_guess.optimal());
  EXPECT_LT((wrong_guess.primal - x).lpNorm<Eigen::Infinity>(), 1e-9);
}

// Larger random problems than enumeration reaches: the same optimum as the dense method
// (itself checked by enumeration), 1e-9 in the objective, 1e-7 in x (the problems'
// conditioning, up to ~1e3, times the solvers' 1e-10 feasibility tolerance). An objective
// limit below the optimum stops with kObjectiveLimit, one above does not.
TEST(SparseDualActiveSetQp, AgreesWithTheDenseMethod) {
  std::mt19937 rng(2006);
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const DenseQp qp = testing::random_feasible_qp(40, 6, 80, trial % 2 == 0 ? 5 : 0, rng);
    const QpResult dense = DualActiveSetQp().solve(qp);
    const QpResult sparse = SparseDualActiveSetQp().solve(sparse_form(qp));
    ASSERT_EQ(sparse.status, dense.status) << trial << ": " << sparse.brief();
    if (!dense.optimal()) continue;
    ++compared;
    EXPECT_NEAR(sparse.objective, dense.objective, 1e-9 * (1.0 + std::abs(dense.objective))) << trial;
    EXPECT_LT((sparse.primal - dense.primal).lpNorm<Eigen::Infinity>(), 1e-7) << trial;
    expect_kkt(qp, sparse);
    const double margin = 1e-3 * (1.0 + std::abs(dense.objective));
    EXPECT_EQ(
        SparseDualActiveSetQp({.objective_limit = dense.objective - margin}).solve(sparse_form(qp)).status,
        QpStatus::kObjectiveLimit);
    EXPECT_EQ(
        SparseDualActiveSetQp({.objective_limit = dense.objective + margin}).solve(sparse_form(qp)).status,
        QpStatus::kOptimal);
  }
  EXPECT_GT(compared, 15);
}

// Redundant equalities (every row of A given twice: rank deficient but consistent) give the
// dense method's optimum on the QP without the copies, to 1e-9 — half of these QPs have
// variables only the equalities pin, where EqualityQpSolver meets a zero pivot first — so
// W's rank is never guessed from the count of equalities.
TEST(SparseDualActiveSetQp, RedundantEqualitiesGiveNoFalseAnswer) {
  std::mt19937 rng(2012);
  for (int trial = 0; trial < 10; ++trial) {
    const DenseQp qp = testing::random_feasible_qp(12, 3, 20, trial % 2 == 0 ? 2 : 0, rng);
    DenseQp doubled = qp;
    doubled.equality_matrix.resize(6, 12);
    doubled.equality_matrix << qp.equality_matrix, qp.equality_matrix;
    doubled.equality_values.resize(6);
    doubled.equality_values << qp.equality_values, qp.equality_values;
    const QpResult dense = DualActiveSetQp().solve(qp);
    const QpResult sparse = SparseDualActiveSetQp().solve(sparse_form(doubled));
    ASSERT_TRUE(dense.optimal()) << trial;
    ASSERT_TRUE(sparse.optimal()) << trial << ": " << sparse.brief();
    EXPECT_NEAR(sparse.objective, dense.objective, 1e-9 * (1.0 + std::abs(dense.objective))) << trial;
  }
}

TEST(SparseDualActiveSetQp, InfeasibleProblemsNameTheConstraint) {
  const DenseQp qp = testing::contradictory_bounds_qp();
  SparseDualActiveSetQp solver;
  const QpResult result = solver.solve(sparse_form(qp));
  EXPECT_EQ(result.status, QpStatus::kInfeasible) << result.brief();
  EXPECT_GE(result.infeasible_constraint, 0);
  const QpResult conflict = solver.solve(sparse_form(testing::contradictory_equalities_qp()));
  EXPECT_EQ(conflict.status, QpStatus::kInfeasible);
  EXPECT_EQ(conflict.infeasible_constraint, -1);
  DenseQp empty_row = qp;  // 0·x ≤ −1
  empty_row.inequality_matrix.setZero();
  EXPECT_EQ(solver.solve(sparse_form(empty_row)).infeasible_constraint, 0);
}

// With no quadratic cost at all and a linear cost on x₁, which no constraint holds, the
// objective has no minimum: the equality solve stagnates as it does for contradictory
// equalities, but (QP) is not infeasible. (Where H is nonzero elsewhere, the regularised
// solve meets its backward-error tolerance with x₁ ~ 1/δ instead: the precondition in the
// header, H positive definite on null(A), is the caller's to check.)
TEST(SparseDualActiveSetQp, UnboundedDirectionIsANumericalFailureNotInfeasible) {
  DenseQp qp;
  qp.hessian = Eigen::MatrixXd::Zero(2, 2);
  qp.linear_cost = Eigen::Vector2d(0.0, 1.0);
  qp.equality_matrix = Eigen::RowVector2d(1.0, 0.0);
  qp.equality_values = Eigen::VectorXd::Constant(1, 2.0);
  qp.inequality_matrix.resize(0, 2);
  qp.inequality_values.resize(0);
  SparseDualActiveSetQp solver;
  const QpResult result = solver.solve(sparse_form(qp));
  EXPECT_EQ(result.status, QpStatus::kNumericalFailure) << result.brief();
  EXPECT_EQ(result.infeasible_constraint, -1);
  qp.equality_matrix = Eigen::Matrix2d::Identity();  // the same shape, now with a unique minimiser
  qp.equality_values = Eigen::Vector2d(2.0, -1.0);
  const QpResult unique = solver.solve(sparse_form(qp));
  ASSERT_TRUE(unique.optimal()) << unique.brief();
  EXPECT_NEAR(unique.primal[1], -1.0, 1e-12);
}

}  // namespace
}  // namespace snapplan::solvers
