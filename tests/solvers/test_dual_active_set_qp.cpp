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

using testing::random_matrix;

// Random strictly convex QP; when `zero_block`, the last variables have no cost and the
// equalities pin them (the structure of the Legendre basis).
DenseQp random_qp(int n, int equalities, int inequalities, int zero_block, std::mt19937& rng,
                  double margin = 0.1) {
  DenseQp qp;
  const Eigen::MatrixXd root = random_matrix(n - zero_block, n - zero_block, rng);
  qp.hessian = Eigen::MatrixXd::Zero(n, n);
  qp.hessian.topLeftCorner(n - zero_block, n - zero_block) =
      root * root.transpose() + 0.1 * Eigen::MatrixXd::Identity(n - zero_block, n - zero_block);
  qp.linear_cost = random_matrix(n, 1, rng);
  qp.equality_matrix = random_matrix(equalities, n, rng);
  qp.equality_values = random_matrix(equalities, 1, rng);
  qp.inequality_matrix = random_matrix(inequalities, n, rng);
  // margin > 0 keeps x = 0 strictly inside the inequalities; margin < 0 may make them empty.
  qp.inequality_values = random_matrix(inequalities, 1, rng).array().abs() + margin;
  return qp;
}

// Independent reference: the optimum is the best feasible point among the minimisers over
// "equalities + every subset of the inequalities held as equalities" (the optimum is one
// of them; every other feasible one costs at least as much). Dense LU on each KKT system.
struct Enumerated {
  bool feasible = false;
  double objective = std::numeric_limits<double>::infinity();
  Eigen::VectorXd x;
};
Enumerated enumerate_active_sets(const DenseQp& qp) {
  const int n = qp.variables();
  const int me = static_cast<int>(qp.equality_matrix.rows());
  const int mi = static_cast<int>(qp.inequality_matrix.rows());
  Enumerated best;
  for (unsigned mask = 0; mask < (1u << mi); ++mask) {
    std::vector<int> rows;
    for (int i = 0; i < mi; ++i)
      if (mask >> i & 1u) rows.push_back(i);
    const int m = me + static_cast<int>(rows.size());
    if (m > n) continue;
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + m, n + m);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
    kkt.topLeftCorner(n, n) = qp.hessian;
    rhs.head(n) = -qp.linear_cost;
    for (int r = 0; r < m; ++r) {
      const Eigen::RowVectorXd row =
          r < me ? qp.equality_matrix.row(r) : qp.inequality_matrix.row(rows[r - me]);
      kkt.block(n + r, 0, 1, n) = row;
      kkt.block(0, n + r, n, 1) = row.transpose();
      rhs[n + r] = r < me ? qp.equality_values[r] : qp.inequality_values[rows[r - me]];
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(kkt);
    if (!lu.isInvertible()) continue;
    const Eigen::VectorXd x = lu.solve(rhs).head(n);
    if (mi > 0 && (qp.inequality_matrix * x - qp.inequality_values).maxCoeff() > 1e-9) continue;
    const double objective = 0.5 * x.dot(qp.hessian * x) + qp.linear_cost.dot(x);
    if (objective < best.objective) best = {true, objective, x};
  }
  return best;
}

// Optimality to 1e-9: the KKT residuals the solver reports, recomputed here.
void expect_kkt(const DenseQp& qp, const QpResult& result) {
  Eigen::VectorXd gradient = qp.hessian * result.primal + qp.linear_cost;
  if (qp.equality_matrix.rows() > 0) gradient += qp.equality_matrix.transpose() * result.equality_multipliers;
  if (qp.inequality_matrix.rows() > 0)
    gradient += qp.inequality_matrix.transpose() * result.inequality_multipliers;
  EXPECT_LT(gradient.lpNorm<Eigen::Infinity>(), 1e-9);
  if (qp.inequality_matrix.rows() > 0) {
    EXPECT_GE(result.inequality_multipliers.minCoeff(), 0.0);
    EXPECT_LT((qp.inequality_matrix * result.primal - qp.inequality_values).maxCoeff(), 1e-9);
  }
  EXPECT_LT(result.complementarity_residual, 1e-9);
}

TEST(DualActiveSetQp, MatchesEnumerationOfActiveSets) {
  std::mt19937 rng(1983);
  int solved = 0, infeasible = 0, active = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const int zero_block = trial % 3 == 0 ? 2 : 0;
    const DenseQp qp = random_qp(7, 2, 9, zero_block, rng, trial % 4 == 3 ? -2.0 : 0.1);
    const Enumerated reference = enumerate_active_sets(qp);
    DualActiveSetQp solver;
    const QpResult result = solver.solve(qp);
    if (!reference.feasible) {
      EXPECT_EQ(result.status, QpStatus::kInfeasible) << "trial " << trial << ": " << result.brief();
      ++infeasible;
      continue;
    }
    ASSERT_TRUE(result.optimal()) << "trial " << trial << ": " << result.brief();
    EXPECT_NEAR(result.objective, reference.objective, 1e-9 * (1.0 + std::abs(reference.objective))) << trial;
    EXPECT_LT((result.primal - reference.x).lpNorm<Eigen::Infinity>(), 1e-8) << trial;
    expect_kkt(qp, result);
    ++solved;
    active += static_cast<int>(result.active_set.size());
  }
  // The family must exercise optima with active constraints and infeasible problems.
  std::printf("enumeration: %d optimal (%d active constraints in all), %d infeasible\n", solved, active,
              infeasible);
  EXPECT_GT(solved, 40);
  EXPECT_GT(active, solved);
  EXPECT_GT(infeasible, 0);
}

// A planted optimum: Legendre-like diagonal Hessian with zero-cost variables, x*, and an
// active set with chosen positive multipliers.
TEST(DualActiveSetQp, RecoversPlantedOptimumAndActiveSet) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(0.5, 2.0);
  const int n = 12, me = 3, mi = 10;
  DenseQp qp;
  qp.hessian = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n - 3; ++i) qp.hessian(i, i) = uniform(rng) / (2 * i + 1);
  qp.equality_matrix = random_matrix(me, n, rng);
  qp.inequality_matrix = random_matrix(mi, n, rng);
  const Eigen::VectorXd x = random_matrix(n, 1, rng), lambda = random_matrix(me, 1, rng);
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(mi);
  const std::vector<int> planted_active = {1, 4, 6};
  for (int i : planted_active) mu[i] = uniform(rng);
  qp.equality_values = qp.equality_matrix * x;
  qp.inequality_values = qp.inequality_matrix * x;
  for (int i = 0; i < mi; ++i)
    if (mu[i] == 0.0) qp.inequality_values[i] += uniform(rng);  // strictly inactive
  qp.linear_cost =
      -qp.hessian * x - qp.equality_matrix.transpose() * lambda - qp.inequality_matrix.transpose() * mu;
  DualActiveSetQp solver;
  const QpResult result = solver.solve(qp);
  ASSERT_TRUE(result.optimal()) << result.brief();
  EXPECT_LT((result.primal - x).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT((result.inequality_multipliers - mu).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT((result.equality_multipliers - lambda).lpNorm<Eigen::Infinity>(), 1e-9);
  std::vector<int> active = result.active_set;
  std::sort(active.begin(), active.end());
  EXPECT_EQ(active, planted_active);
  expect_kkt(qp, result);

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
  // Contradictory equalities: x₀ = 1 and x₀ = 2.
  DenseQp equalities = qp;
  equalities.inequality_matrix.resize(0, 2);
  equalities.inequality_values.resize(0);
  equalities.equality_matrix.resize(2, 2);
  equalities.equality_matrix << 1, 0, 1, 0;
  equalities.equality_values.resize(2);
  equalities.equality_values << 1, 2;
  const QpResult conflict = solver.solve(equalities);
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
