// The dual active-set QP against brute-force enumeration of active sets, planted optima,
// and the direct KKT solver; warm starts, added constraints and infeasibility.
#include "qp_examples.h"
#include "snapplan/planner/formulation/min_snap_problem.h"
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/equality_qp.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

namespace snapplan::solvers {
namespace {

using testing::expect_kkt;
using testing::random_matrix;

TEST(DualActiveSetQp, MatchesEnumerationOfActiveSets) {
  testing::expect_enumeration_matches([](const DenseQp& qp) { return DualActiveSetQp().solve(qp); });
}

// A planted optimum: Legendre-like diagonal Hessian with zero-cost variables, x*, and an
// active set with chosen positive multipliers.
TEST(DualActiveSetQp, RecoversPlantedOptimumAndActiveSet) {
  const testing::PlantedOptimum planted = testing::planted_optimum();
  const DenseQp& qp = planted.qp;
  const Eigen::VectorXd& x = planted.x;
  DualActiveSetQp solver;
  const QpResult result = solver.solve(qp);
  testing::expect_planted(planted, result);

  // Warm start from the optimal active set: zero iterations, the same answer.
  DualActiveSetQp warm;
  const QpResult again = warm.solve(qp, result.active_set);
  ASSERT_TRUE(again.optimal());
  EXPECT_EQ(again.iterations, 0);
  EXPECT_LT((again.primal - x).lpNorm<Eigen::Infinity>(), 1e-9);
  // A guess with a wrong extra constraint is released and still gives the optimum.
  const QpResult wrong_guess = warm.solve(qp, {0, 1, 2, 4, 6});
  ASSERT_TRUE(wrong_guess.optimal());
  EXPECT_LT((wrong_guess.primal - x).lpNorm<Eigen::Infinity>(), 1e-9);
}

// Adding constraints to a solved problem and resuming equals solving from scratch.
TEST(DualActiveSetQp, AddedConstraintsResumeToTheFreshOptimum) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    DenseQp qp = testing::random_feasible_qp(8, 2, 5, 0, rng);
    DualActiveSetQp solver;
    const QpResult first = solver.solve(qp);
    if (!first.optimal()) continue;
    // A cut through the current optimum, so it is violated.
    Eigen::MatrixXd cut = random_matrix(2, 8, rng);
    Eigen::VectorXd values = cut * first.primal - Eigen::VectorXd::Constant(2, 0.3);
    solver.add_inequalities(cut, values);
    const QpResult resumed = solver.resume();
    DenseQp augmented = qp;
    augmented.inequality_matrix.conservativeResize(7, 8);
    augmented.inequality_matrix.bottomRows(2) = cut;
    augmented.inequality_values.conservativeResize(7);
    augmented.inequality_values.tail(2) = values;
    DualActiveSetQp fresh_solver;
    const QpResult fresh = fresh_solver.solve(augmented);
    ASSERT_EQ(resumed.status, fresh.status) << trial;
    if (!fresh.optimal()) continue;
    EXPECT_NEAR(resumed.objective, fresh.objective, 1e-9 * (1.0 + std::abs(fresh.objective)));
    EXPECT_LT((resumed.primal - fresh.primal).lpNorm<Eigen::Infinity>(), 1e-8);
    EXPECT_GE(resumed.objective, first.objective - 1e-12);  // constraints only add cost
    expect_kkt(augmented, resumed);
  }
}

// solve_with: the root problem plus node rows, from the parent's active set, equals a fresh
// solve of the combined problem (1e-8); a second node replaces the first node's rows. An
// objective limit below the optimum stops early with kObjectiveLimit, one above it does not.
TEST(DualActiveSetQp, NodeSolvesMatchFreshSolvesAndStopAtTheObjectiveLimit) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    const DenseQp qp = testing::random_feasible_qp(8, 2, 5, 0, rng);
    DualActiveSetQp solver;
    const QpResult root = solver.solve(qp);
    if (!root.optimal()) continue;
    for (int node = 0; node < 2; ++node) {
      const Eigen::MatrixXd rows = random_matrix(2, 8, rng);
      const Eigen::VectorXd values = rows * root.primal - Eigen::VectorXd::Constant(2, 0.2 + 0.1 * node);
      const QpResult warm = solver.solve_with(rows, values, root.active_set);
      DenseQp augmented = qp;
      augmented.inequality_matrix.conservativeResize(7, 8);
      augmented.inequality_matrix.bottomRows(2) = rows;
      augmented.inequality_values.conservativeResize(7);
      augmented.inequality_values.tail(2) = values;
      const QpResult fresh = DualActiveSetQp().solve(augmented);
      ASSERT_EQ(warm.status, fresh.status) << trial;
      if (!fresh.optimal()) continue;
      EXPECT_LT((warm.primal - fresh.primal).lpNorm<Eigen::Infinity>(), 1e-8);
      expect_kkt(augmented, warm);
      DualActiveSetQp limited({.objective_limit = fresh.objective - 1e-3 * (1 + std::abs(fresh.objective))});
      EXPECT_EQ(limited.solve(augmented).status, QpStatus::kObjectiveLimit) << trial;
      DualActiveSetQp generous({.objective_limit = fresh.objective + 1e-6 * (1 + std::abs(fresh.objective))});
      EXPECT_EQ(generous.solve(augmented).status, QpStatus::kOptimal) << trial;
    }
  }
}

TEST(DualActiveSetQp, InfeasibleProblemsNameTheConstraint) {
  const DenseQp qp = testing::contradictory_bounds_qp();
  DualActiveSetQp solver;
  const QpResult result = solver.solve(qp);
  EXPECT_EQ(result.status, QpStatus::kInfeasible) << result.brief();
  EXPECT_GE(result.infeasible_constraint, 0);
  const QpResult conflict = solver.solve(testing::contradictory_equalities_qp());
  EXPECT_EQ(conflict.status, QpStatus::kInfeasible);
  EXPECT_EQ(conflict.infeasible_constraint, -1);
}

TEST(DualActiveSetQp, NonUniqueMinimiserIsANumericalFailure) {
  DenseQp qp;
  qp.hessian = Eigen::MatrixXd::Zero(2, 2);
  qp.hessian(0, 0) = 1.0;  // x₁ has no cost and no constraint
  qp.linear_cost = Eigen::VectorXd::Zero(2);
  qp.equality_matrix.resize(0, 2);
  qp.equality_values.resize(0);
  qp.inequality_matrix.resize(0, 2);
  qp.inequality_values.resize(0);
  DualActiveSetQp solver;
  EXPECT_EQ(solver.solve(qp).status, QpStatus::kNumericalFailure);
  qp.hessian(0, 1) = 1.0;  // not symmetric
  EXPECT_THROW(solver.solve(qp), std::invalid_argument);
}

// On a real min-snap problem (the x axis of a 4-segment plan) with velocity bounds at
// sample points: without active bounds it equals the direct KKT solve; with tight bounds
// the KKT conditions hold and the bounds are met.
TEST(DualActiveSetQp, MinSnapWithVelocityBounds) {
  using namespace snapplan::planner;
  const std::vector<double> durations = {2.0, 1.5, 2.5, 2.0};
  FixedPattern pattern = {0xF, 0x1, 0x1, 0x1, 0xF};
  const MinSnapProblem problem(LegendreBasis::get(10, 4), durations, pattern);
  std::vector<FixedValues> fixed(5);
  const double positions[] = {0.0, 1.0, 3.0, 2.0, 4.0};
  for (int i = 0; i < 5; ++i) {
    fixed[i][0] = positions[i];
    if (i == 0 || i == 4)
      for (int order = 1; order <= 3; ++order) fixed[i][order] = 0.0;
  }
  DenseQp qp;
  qp.hessian = Eigen::MatrixXd(problem.hessian());
  qp.linear_cost = Eigen::VectorXd::Zero(problem.variable_count());
  qp.equality_matrix = Eigen::MatrixXd(problem.constraint_matrix());
  qp.equality_values = problem.constraint_values(fixed);
  EqualityQpSolver direct;
  const auto reference = direct.solve(problem.hessian(), problem.constraint_matrix(),
                                      Eigen::MatrixXd(qp.linear_cost), Eigen::MatrixXd(qp.equality_values));
  ASSERT_TRUE(reference.optimal());
  // |velocity| ≤ limit at 8 points per segment.
  auto bounded = [&](double limit) {
    DenseQp bounded_qp = qp;
    std::vector<Eigen::RowVectorXd> rows;
    for (int w = 0; w < 4; ++w)
      for (int j = 1; j <= 8; ++j) {
        Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(problem.variable_count());
        row.segment(w * 10, 10) = problem.basis().row(durations[w] * j / 9.0, durations[w], 1);
        rows.push_back(row);
        rows.push_back(-row);
      }
    bounded_qp.inequality_matrix.resize(static_cast<int>(rows.size()), problem.variable_count());
    for (size_t r = 0; r < rows.size(); ++r) bounded_qp.inequality_matrix.row(static_cast<int>(r)) = rows[r];
    bounded_qp.inequality_values = Eigen::VectorXd::Constant(static_cast<int>(rows.size()), limit);
    return bounded_qp;
  };
  DualActiveSetQp solver;
  const DenseQp loose = bounded(100.0);
  const QpResult free = solver.solve(loose);
  ASSERT_TRUE(free.optimal()) << free.brief();
  EXPECT_TRUE(free.active_set.empty());
  EXPECT_LT((free.primal - reference.primal.col(0)).lpNorm<Eigen::Infinity>(), 1e-9);
  const double peak = (loose.inequality_matrix * free.primal).maxCoeff();
  const DenseQp tight = bounded(0.8 * peak);
  const QpResult limited = solver.solve(tight);
  ASSERT_TRUE(limited.optimal()) << limited.brief();
  EXPECT_FALSE(limited.active_set.empty());
  EXPECT_GT(limited.objective, free.objective);
  expect_kkt(tight, limited);
}

}  // namespace
}  // namespace snapplan::solvers
