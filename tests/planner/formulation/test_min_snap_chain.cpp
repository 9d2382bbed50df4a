// The chain solver (formulation/min_snap_chain.h) against two independent routes: the sparse
// KKT solve of MinSnapProblem (same variables: the coefficients must agree) and the
// long-double power-basis reference (the cost must agree), on random families of durations
// and fixed patterns; its duration gradient against MinSnapProblem's multipliers and against
// finite differences; its refusals; and the direct solver's choice of route.
#include "snapplan/planner/formulation/direct_min_snap.h"
#include "snapplan/planner/formulation/min_snap_chain.h"

#include "reference_min_snap.h"

#include <gtest/gtest.h>

#include <random>

namespace snapplan::planner {
namespace {

struct Family {
  std::vector<double> durations;
  FixedPattern pattern;
  std::vector<std::vector<FixedValues>> values;  // three columns

  std::vector<const std::vector<FixedValues>*> columns() const {
    std::vector<const std::vector<FixedValues>*> out;
    for (const auto& column : values) out.push_back(&column);
    return out;
  }
  std::vector<double> times() const {
    std::vector<double> t{0.0};
    for (double d : durations) t.push_back(t.back() + d);
    return t;
  }
};

// m segments, durations in [0.5, 2] × `ratio` on every third, positions fixed at every
// keyframe but (when `waypoints_free`) the interior ones, the ends at rest up to order k − 1,
// and random other orders ≤ k fixed at interior keyframes.
Family random_family(int m, int k, unsigned seed, double ratio = 1.0, bool waypoints_free = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> duration(0.5, 2.0), value(-1.0, 1.0), coin(0.0, 1.0);
  Family family;
  for (int w = 0; w < m; ++w) family.durations.push_back(duration(rng) * (w % 3 == 1 ? ratio : 1.0));
  family.pattern.assign(m + 1, 0u);
  family.values.assign(3, std::vector<FixedValues>(m + 1));
  for (int i = 0; i <= m; ++i) {
    const bool end = i == 0 || i == m;
    for (int order = 0; order <= k; ++order) {
      const bool fixed = end ? order < k : order == 0 ? !waypoints_free : coin(rng) < 0.2;
      if (!fixed) continue;
      family.pattern[i] |= 1u << order;
      for (auto& column : family.values) column[i][order] = end && order > 0 ? 0.0 : value(rng);
    }
  }
  return family;
}

struct Sparse {
  solvers::EqualityQpResult result;
  Eigen::VectorXd gradient;  // of column 0's cost
};

Sparse sparse_solve(const std::shared_ptr<const LegendreBasis>& basis, const Family& family) {
  const MinSnapProblem problem(basis, family.durations, family.pattern);
  Eigen::MatrixXd b(problem.constraint_count(), 3);
  for (int c = 0; c < 3; ++c) b.col(c) = problem.constraint_values(family.values[c]);
  solvers::EqualityQpSolver solver({.ordering = solvers::KktOrdering::kBanded});
  Sparse out{solver.solve(problem.hessian(), problem.constraint_matrix(),
                          Eigen::MatrixXd::Zero(problem.variable_count(), 3), b),
             {}};
  if (out.result.optimal())
    out.gradient = problem.duration_gradient(out.result.primal.col(0), out.result.multipliers.col(0));
  return out;
}

double cost(const LegendreBasis& basis, const std::vector<double>& durations, const Eigen::VectorXd& x) {
  double total = 0.0;
  const int n = basis.coefficients();
  for (size_t w = 0; w < durations.size(); ++w) {
    const Eigen::VectorXd weights = basis.cost_weights(durations[w]);
    for (int p = 0; p < n; ++p) total += weights[p] * x[w * n + p] * x[w * n + p];
  }
  return total;
}

// n ≥ 2k + 2 for k = 2, 3, 4 and n up to 15; 1, 2 and 12 segments. Coefficients agree with the
// sparse solve to 1e-9 of their largest (both are double-precision solves of systems with
// condition numbers ~1e5 here), costs with the long-double reference to 1e-9 — 1e-8 at
// n = 15, where the reference's power basis (u¹⁴ on [0, 1]) is itself only that accurate:
// there the chain and the sparse solve agree with each other to 1e-13 and both differ from
// it by 3.6e-9.
TEST(MinSnapChain, EqualsTheSparseKktSolveAndTheReference) {
  int cases = 0;
  for (auto [n, k] : {std::pair{6, 2}, {8, 3}, {10, 4}, {12, 4}, {15, 4}, {10, 2}})
    for (int m : {1, 2, 12})
      for (bool waypoints_free : {false, true}) {
        const unsigned seed = static_cast<unsigned>(100 * n + 10 * k + m + (waypoints_free ? 7 : 0));
        const Family family = random_family(m, k, seed, 1.0, waypoints_free);
        const auto basis = LegendreBasis::get(n, k);
        ASSERT_TRUE(MinSnapChain::applies(*basis, family.pattern));
        MinSnapChain chain;
        Eigen::MatrixXd coefficients;
        ASSERT_TRUE(chain.solve(*basis, family.durations, family.pattern, family.columns(), coefficients))
            << chain.message();
        const Sparse sparse = sparse_solve(basis, family);
        ASSERT_TRUE(sparse.result.optimal()) << sparse.result.brief();
        EXPECT_EQ(chain.conditions(),
                  MinSnapProblem(basis, family.durations, family.pattern).constraint_count());
        EXPECT_LT((coefficients - sparse.result.primal).lpNorm<Eigen::Infinity>(),
                  1e-9 * sparse.result.primal.lpNorm<Eigen::Infinity>())
            << "n " << n << " k " << k << " m " << m;
        for (int c = 0; c < 3; ++c) {
          const double reference =
              static_cast<double>(testing::reference_min_snap(family.times(), family.values[c], n, k).cost);
          EXPECT_NEAR(cost(*basis, family.durations, coefficients.col(c)), reference,
                      (n > 12 ? 1e-8 : 1e-9) * reference)
              << "n " << n << " k " << k << " m " << m << " column " << c;
        }
        ++cases;
      }
  EXPECT_EQ(cases, 36);
}

// Every third segment 20× and 150× longer (what segment-time optimisation visits): still the
// reference's cost to 1e-8. At 10³× and 10⁴× the boundary system's condition grows as the
// ratio^(2k−1): the chain either reaches the reference to 1e-6 or refuses (the planner then
// takes the sparse path) — it never returns a wrong answer.
TEST(MinSnapChain, VeryUnequalDurationsReachTheReferenceOrAreRefused) {
  const auto basis = LegendreBasis::get(10, 4);
  for (double ratio : {20.0, 150.0, 1e3, 1e4}) {
    const Family family = random_family(9, 4, 3u, ratio);
    MinSnapChain chain;
    Eigen::MatrixXd coefficients;
    const bool solved = chain.solve(*basis, family.durations, family.pattern, family.columns(), coefficients);
    if (ratio <= 150.0) {
      ASSERT_TRUE(solved) << ratio << ": " << chain.message();
    }
    if (!solved) continue;
    const double reference =
        static_cast<double>(testing::reference_min_snap(family.times(), family.values[0], 10, 4).cost);
    EXPECT_NEAR(cost(*basis, family.durations, coefficients.col(0)), reference,
                (ratio > 200.0 ? 1e-6 : 1e-8) * reference)
        << "ratio " << ratio;
  }
}

// ∂J/∂T̃_w from the boundary system equals MinSnapProblem's (from its multipliers, a different
// formula) to 1e-8 relative, and a central difference of the chain's own optimal cost
// (step 1e-6: truncation ~1e-12, rounding ~1e-10 relative).
TEST(MinSnapChain, DurationGradientMatchesTheMultipliersAndFiniteDifferences) {
  for (auto [n, k] : {std::pair{10, 4}, {8, 3}}) {
    const auto basis = LegendreBasis::get(n, k);
    const Family family = random_family(6, k, 11u);
    MinSnapChain chain;
    Eigen::MatrixXd coefficients;
    ASSERT_TRUE(chain.solve(*basis, family.durations, family.pattern, family.columns(), coefficients));
    const Eigen::VectorXd gradient = chain.duration_gradient(0);
    const Sparse sparse = sparse_solve(basis, family);
    ASSERT_TRUE(sparse.result.optimal());
    EXPECT_LT((gradient - sparse.gradient).lpNorm<Eigen::Infinity>(),
              1e-8 * sparse.gradient.lpNorm<Eigen::Infinity>());
    for (size_t w = 0; w < family.durations.size(); ++w) {
      double costs[2];
      for (int side = 0; side < 2; ++side) {
        Family moved = family;
        moved.durations[w] += side == 0 ? -1e-6 : 1e-6;
        Eigen::MatrixXd x;
        ASSERT_TRUE(chain.solve(*basis, moved.durations, moved.pattern, moved.columns(), x));
        costs[side] = cost(*basis, moved.durations, x.col(0));
      }
      EXPECT_NEAR(gradient[w], (costs[1] - costs[0]) / 2e-6, 1e-6 * gradient.lpNorm<Eigen::Infinity>())
          << "segment " << w;
    }
  }
}

// DirectMinSnapSolver takes the chain where it applies (n = 10) and the sparse KKT solve where
// it does not (n = 8 with snap); either way cost and duration gradient equal the sparse
// solve's (1e-9 and 1e-8 relative), and the route's residual is within the acceptance the
// route applies (the chain's relative 1e-9; the sparse solve's refinement reaches ~1e-15).
TEST(DirectMinSnapSolver, ChoosesTheChainWhereItAppliesAndTheSparseSolveElsewhere) {
  for (int n : {10, 8}) {
    const auto basis = LegendreBasis::get(n, 4);
    const Family family = random_family(7, 3, 21u);  // orders ≤ 3 fixed: valid for both bases
    DirectMinSnapSolver solver;
    ASSERT_TRUE(solver.solve(basis, family.durations, family.pattern, family.columns())) << solver.message();
    EXPECT_EQ(solver.used_chain(), n == 10);
    const Sparse sparse = sparse_solve(basis, family);
    ASSERT_TRUE(sparse.result.optimal());
    const double expected = cost(*basis, family.durations, sparse.result.primal.col(0));
    EXPECT_NEAR(solver.cost(0), expected, 1e-9 * expected) << n;
    EXPECT_LT((solver.duration_gradient(0) - sparse.gradient).lpNorm<Eigen::Infinity>(),
              1e-8 * sparse.gradient.lpNorm<Eigen::Infinity>())
        << n;
    EXPECT_LE(solver.residual(), 1e-9) << n;
  }
}

// A column that fixes one constant position and zero derivatives (a heading nobody gave: yaw
// fixed at the start, at rest at both ends; k = 2) is that constant, with no system solved:
// equal to the sparse solve's coefficients to 1e-9 of the largest (the sparse solve's own rounding
// on a 40-segment chain pinned at its ends is 4e-12), zero cost and gradient, and the same
// count of conditions as MinSnapProblem's rows. One column that moves sends every column to
// the chain.
TEST(DirectMinSnapSolver, AConstantColumnIsItsOwnSolution) {
  const auto basis = LegendreBasis::get(10, 2);
  Family family = random_family(40, 2, 8u);
  family.pattern.assign(family.durations.size() + 1, 0u);
  family.pattern.front() = family.pattern.back() = 0b010;
  family.pattern.front() |= 0b001;
  family.pattern[17] |= 0b001;  // a keyframe that repeats the start's heading
  const double headings[] = {0.0, 1.25, -3.0};
  for (int c = 0; c < 3; ++c) {
    family.values[c].assign(family.pattern.size(), FixedValues{});
    family.values[c].front()[0] = family.values[c][17][0] = headings[c];
    family.values[c].front()[1] = family.values[c].back()[1] = 0.0;
  }
  DirectMinSnapSolver solver;
  ASSERT_TRUE(solver.solve(basis, family.durations, family.pattern, family.columns())) << solver.message();
  EXPECT_TRUE(solver.used_constant());
  const Sparse sparse = sparse_solve(basis, family);
  ASSERT_TRUE(sparse.result.optimal()) << sparse.result.brief();
  EXPECT_LT((solver.coefficients() - sparse.result.primal).lpNorm<Eigen::Infinity>(), 1e-9 * 3.0);
  EXPECT_EQ(solver.conditions(), MinSnapProblem(basis, family.durations, family.pattern).constraint_count());
  EXPECT_EQ(solver.cost(2), 0.0);
  EXPECT_EQ(solver.duration_gradient(1).lpNorm<Eigen::Infinity>(), 0.0);

  family.values[1][17][0] = 1.5;  // now column 1 turns
  ASSERT_TRUE(solver.solve(basis, family.durations, family.pattern, family.columns())) << solver.message();
  EXPECT_FALSE(solver.used_constant());
  EXPECT_TRUE(solver.used_chain());
  EXPECT_GT(solver.cost(1), 0.0);
}

// Where the reduction is not exact it does not apply: n < 2k + 2 (n = 8 for snap: a segment
// cannot meet arbitrary derivatives 0..4 at both ends) or an order above k fixed. A problem
// without a unique optimum (no position fixed anywhere: the cost ignores a constant shift) is
// refused, naming the keyframe where the sweep lost definiteness.
TEST(MinSnapChain, AppliesOnlyWhereExactAndRefusesSingularSystems) {
  const Family family = random_family(4, 4, 5u);
  EXPECT_TRUE(MinSnapChain::applies(*LegendreBasis::get(10, 4), family.pattern));
  EXPECT_FALSE(MinSnapChain::applies(*LegendreBasis::get(8, 4), family.pattern));
  FixedPattern jerk = random_family(4, 2, 5u).pattern;
  jerk[2] |= 1u << 3;
  EXPECT_FALSE(MinSnapChain::applies(*LegendreBasis::get(10, 2), jerk));

  Family shift = family;
  for (unsigned& bits : shift.pattern) bits &= ~1u;
  MinSnapChain chain;
  Eigen::MatrixXd coefficients;
  EXPECT_FALSE(
      chain.solve(*LegendreBasis::get(10, 4), shift.durations, shift.pattern, shift.columns(), coefficients));
  EXPECT_NE(chain.message().find("not numerically positive definite at keyframe"), std::string::npos)
      << chain.message();
}

}  // namespace
}  // namespace snapplan::planner
