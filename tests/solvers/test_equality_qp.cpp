// The direct KKT solver against planted optima and a dense second solve.
#include "snapplan/solvers/equality_qp.h"

#include <gtest/gtest.h>

#include <random>

namespace snapplan::solvers {
namespace {

SparseMatrix sparse(const Eigen::MatrixXd& dense) { return dense.sparseView(); }

struct PlantedQp {
  Eigen::MatrixXd hessian, constraints;
  Eigen::VectorXd x, lambda, g, b;
};

// Random convex QP whose optimum (x, λ) is chosen first: g = −Hx − Aᵀλ, b = Ax. When
// `semidefinite`, the last `zero_block` variables have no cost at all (as the monomial
// coefficients of the Legendre basis), and A must pin them down.
PlantedQp planted(int n, int m, int zero_block, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  PlantedQp qp;
  Eigen::MatrixXd root(n - zero_block, n - zero_block);
  for (int i = 0; i < root.size(); ++i) root.data()[i] = normal(rng);
  qp.hessian = Eigen::MatrixXd::Zero(n, n);
  qp.hessian.topLeftCorner(n - zero_block, n - zero_block) =
      root * root.transpose() + Eigen::MatrixXd::Identity(n - zero_block, n - zero_block);
  qp.constraints.resize(m, n);
  for (int i = 0; i < qp.constraints.size(); ++i) qp.constraints.data()[i] = normal(rng);
  qp.x.resize(n);
  qp.lambda.resize(m);
  for (int i = 0; i < n; ++i) qp.x[i] = normal(rng);
  for (int i = 0; i < m; ++i) qp.lambda[i] = normal(rng);
  qp.g = -qp.hessian * qp.x - qp.constraints.transpose() * qp.lambda;
  qp.b = qp.constraints * qp.x;
  return qp;
}

// Planted optima are recovered to 1e-10 (condition numbers here are below 1e4, so
// double precision gives ~1e-12; refinement makes the KKT residual ~1e-15).
TEST(EqualityQp, RecoversPlantedOptimum) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const int n = 12, m = 5, zero_block = 3;
    const PlantedQp qp = planted(n, m, zero_block, seed);
    EqualityQpSolver solver;
    const EqualityQpResult result = solver.solve(sparse(qp.hessian), sparse(qp.constraints), qp.g, qp.b);
    ASSERT_TRUE(result.optimal()) << result.brief();
    EXPECT_LT((result.primal.col(0) - qp.x).lpNorm<Eigen::Infinity>(), 1e-10) << seed;
    EXPECT_LT((result.multipliers.col(0) - qp.lambda).lpNorm<Eigen::Infinity>(), 1e-10) << seed;
    EXPECT_LT(result.feasibility_residual, 1e-12);
  }
}

// solve_again: another planted optimum of the same H and A through the factorisation of the
// first solve, to 1e-10 as a fresh solve; a loose tolerance stops refinement earlier (the
// residual it returns meets it) and still lands within 1e-6; without an optimal solve first
// it refuses.
TEST(EqualityQp, SolveAgainReusesTheFactorisation) {
  const PlantedQp first = planted(12, 5, 3, 41);
  EqualityQpSolver solver;
  Eigen::VectorXd x, lambda;
  EXPECT_THROW(solver.solve_again(first.g, first.b, x, lambda, 1e-14), std::invalid_argument);
  ASSERT_TRUE(solver.solve(sparse(first.hessian), sparse(first.constraints), first.g, first.b).optimal());
  for (unsigned seed = 42; seed < 47; ++seed) {
    PlantedQp other = planted(12, 5, 3, seed);  // only its x and λ: H and A stay the first's
    other.g = -first.hessian * other.x - first.constraints.transpose() * other.lambda;
    other.b = first.constraints * other.x;
    EXPECT_LE(solver.solve_again(other.g, other.b, x, lambda, 1e-14), 1e-14);
    EXPECT_LT((x - other.x).lpNorm<Eigen::Infinity>(), 1e-10) << seed;
    EXPECT_LT((lambda - other.lambda).lpNorm<Eigen::Infinity>(), 1e-10) << seed;
    EXPECT_LE(solver.solve_again(other.g, other.b, x, lambda, 1e-8), 1e-8);
    EXPECT_LT((x - other.x).lpNorm<Eigen::Infinity>(), 1e-6) << seed;
  }
}

// Several right-hand sides share one factorisation; each matches a dense LU of K.
TEST(EqualityQp, MultipleRightHandSidesMatchDenseSolve) {
  const PlantedQp qp = planted(10, 4, 2, 99);
  Eigen::MatrixXd g(10, 3), b(4, 3);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (int i = 0; i < g.size(); ++i) g.data()[i] = normal(rng);
  for (int i = 0; i < b.size(); ++i) b.data()[i] = normal(rng);
  EqualityQpSolver solver;
  const EqualityQpResult result = solver.solve(sparse(qp.hessian), sparse(qp.constraints), g, b);
  ASSERT_TRUE(result.optimal()) << result.brief();
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(14, 14);
  kkt.topLeftCorner(10, 10) = qp.hessian;
  kkt.topRightCorner(10, 4) = qp.constraints.transpose();
  kkt.bottomLeftCorner(4, 10) = qp.constraints;
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXd rhs(14);
    rhs << -g.col(c), b.col(c);
    const Eigen::VectorXd dense = kkt.fullPivLu().solve(rhs);
    EXPECT_LT((result.primal.col(c) - dense.head(10)).lpNorm<Eigen::Infinity>(), 1e-10);
    EXPECT_LT((result.multipliers.col(c) - dense.tail(4)).lpNorm<Eigen::Infinity>(), 1e-10);
  }
}

// A diagonal Hessian and no constraints: every variable is eliminated and nothing is left to
// factor (this once threw "AMD ordering failed"); x = −H⁻¹g exactly.
TEST(EqualityQp, EverythingEliminatedLeavesNothingToFactor) {
  Eigen::MatrixXd hessian = Eigen::Vector2d(2.0, 4.0).asDiagonal();
  const Eigen::MatrixXd g = Eigen::Vector2d(1.0, -2.0);
  EqualityQpSolver solver;
  const EqualityQpResult result =
      solver.solve(sparse(hessian), SparseMatrix(0, 2), g, Eigen::MatrixXd::Zero(0, 1));
  ASSERT_TRUE(result.optimal()) << result.brief();
  EXPECT_DOUBLE_EQ(result.primal(0, 0), -0.5);
  EXPECT_DOUBLE_EQ(result.primal(1, 0), 0.5);
  EXPECT_EQ(result.eliminated_variables, 2);
}

TEST(EqualityQp, ReusesAnalysisForTheSamePattern) {
  const PlantedQp first = planted(8, 3, 1, 3), second = planted(8, 3, 1, 4);
  EqualityQpSolver solver;
  const auto a = solver.solve(sparse(first.hessian), sparse(first.constraints), first.g, first.b);
  const auto b = solver.solve(sparse(second.hessian), sparse(second.constraints), second.g, second.b);
  EXPECT_FALSE(a.reused_analysis);
  EXPECT_TRUE(b.reused_analysis);
  ASSERT_TRUE(b.optimal());
  EXPECT_LT((b.primal.col(0) - second.x).lpNorm<Eigen::Infinity>(), 1e-10);
}

// x₀ = 1 and x₀ = 2 cannot both hold: refinement cannot remove the residual.
TEST(EqualityQp, ContradictoryConstraintsAreSingular) {
  Eigen::MatrixXd hessian = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd constraints(2, 2);
  constraints << 1, 0, 1, 0;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(2), b(2);
  b << 1, 2;
  EqualityQpSolver solver;
  const auto result = solver.solve(sparse(hessian), sparse(constraints), g, b);
  EXPECT_EQ(result.status, EqualityQpStatus::kSingular) << result.brief();
  // The same constraint twice, consistently, still gives the right answer.
  b << 1, 1;
  const auto redundant = solver.solve(sparse(hessian), sparse(constraints), g, b);
  ASSERT_TRUE(redundant.optimal()) << redundant.brief();
  EXPECT_NEAR(redundant.primal(0, 0), 1.0, 1e-10);
  EXPECT_NEAR(redundant.primal(1, 0), 0.0, 1e-10);
}

// Every equality given twice on planted QPs whose last variables have no cost: the reduced
// matrix is singular in exact arithmetic, and the first factorisation meets a zero pivot on
// some of them; the solve factors again with larger δ, ε and recovers x to 1e-9 (λ is no
// longer unique: its two copies share the planted one, so their sum is compared).
TEST(EqualityQp, EqualitiesGivenTwiceStillGiveThePlantedOptimum) {
  int refactored = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const int n = 12, m = 5, zero_block = 3;
    const PlantedQp qp = planted(n, m, zero_block, seed);
    Eigen::MatrixXd doubled(2 * m, n);
    doubled << qp.constraints, qp.constraints;
    Eigen::VectorXd b(2 * m);
    b << qp.b, qp.b;
    EqualityQpSolver solver;
    const EqualityQpResult result = solver.solve(sparse(qp.hessian), sparse(doubled), qp.g, b);
    ASSERT_TRUE(result.optimal()) << seed << ": " << result.brief() << ", factorisations "
                                  << result.factorizations;
    refactored += result.factorizations > 1;
    EXPECT_LT((result.primal.col(0) - qp.x).lpNorm<Eigen::Infinity>(), 1e-9) << seed;
    const Eigen::VectorXd shared = result.multipliers.col(0).head(m) + result.multipliers.col(0).tail(m);
    EXPECT_LT((shared - qp.lambda).lpNorm<Eigen::Infinity>(), 1e-8) << seed;
  }
  EXPECT_GT(refactored, 0);  // the case this is about happened
}

TEST(EqualityQp, StatusStartsAsNotRunAndOptionsValidate) {
  EqualityQpResult result;
  EXPECT_EQ(result.status, EqualityQpStatus::kNotRun);
  EXPECT_EQ(to_string(result.status), "not_run");
  std::string why;
  EqualityQpOptions options;
  EXPECT_TRUE(options.valid(&why));
  options.primal_regularization = 0.0;
  EXPECT_FALSE(options.valid(&why));
  EXPECT_NE(why.find("primal_regularization"), std::string::npos);
  options = {};
  options.max_refinement_steps = 0;
  EXPECT_FALSE(options.valid(&why));
  options = {};
  options.acceptable_tolerance = options.tolerance / 2;
  EXPECT_FALSE(options.valid(&why));
  EXPECT_THROW(EqualityQpSolver{options}, std::invalid_argument);
  EqualityQpSolver solver;
  EXPECT_THROW(solver.solve(SparseMatrix(3, 3), SparseMatrix(1, 2), Eigen::MatrixXd::Zero(3, 1),
                            Eigen::MatrixXd::Zero(1, 1)),
               std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::solvers
