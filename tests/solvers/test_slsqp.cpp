// The SLSQP adapter against a closed form: the Euclidean projection of c onto the simplex
// {x ≥ 0, Σ x = 1} is x_i = max(c_i − τ, 0) with τ chosen so the sum is 1 (sort-based
// formula). Plus bounds on their own, and bad sizes.
#include "snapplan/solvers/slsqp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

namespace snapplan::solvers {
namespace {

std::vector<double> simplex_projection(std::vector<double> c) {
  std::vector<double> sorted = c;
  std::sort(sorted.rbegin(), sorted.rend());
  double sum = 0.0, tau = 0.0;
  for (size_t k = 0; k < sorted.size(); ++k) {
    sum += sorted[k];
    const double candidate = (sum - 1.0) / (k + 1.0);
    if (sorted[k] - candidate > 0.0) tau = candidate;
  }
  for (double& v : c) v = std::max(v - tau, 0.0);
  return c;
}

SlsqpProblem distance_to(const std::vector<double>& c) {
  SlsqpProblem problem;
  problem.objective = [c](const std::vector<double>& x, std::vector<double>& gradient) {
    double value = 0.0;
    for (size_t i = 0; i < x.size(); ++i) {
      value += 0.5 * (x[i] - c[i]) * (x[i] - c[i]);
      if (!gradient.empty()) gradient[i] = x[i] - c[i];
    }
    return value;
  };
  problem.lower.assign(c.size(), 0.0);
  problem.upper.assign(c.size(), std::numeric_limits<double>::infinity());
  return problem;
}

// Random points, some projections with active bounds: x to 1e-8 (a strictly convex QP that
// SLSQP solves in a few exact Newton-like steps).
TEST(Slsqp, ProjectsOntoTheSimplex) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> value(-0.5, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> c(2 + trial % 6);
    for (double& v : c) v = value(rng);
    SlsqpProblem problem = distance_to(c);
    problem.sums.push_back({0, static_cast<int>(c.size()), 1.0});
    const SlsqpResult result = minimize_with_slsqp(problem, std::vector<double>(c.size(), 1.0 / c.size()));
    ASSERT_TRUE(result.converged) << result.message;
    const std::vector<double> expected = simplex_projection(c);
    for (size_t i = 0; i < c.size(); ++i) EXPECT_NEAR(result.x[i], expected[i], 1e-8) << trial;
    EXPECT_NEAR(std::accumulate(result.x.begin(), result.x.end(), 0.0), 1.0, 1e-12);
  }
}

TEST(Slsqp, BoundsAloneClipTheMinimiser) {
  const SlsqpResult result = minimize_with_slsqp(distance_to({-1.0, 2.0}), {0.5, 0.5});
  ASSERT_TRUE(result.converged);
  EXPECT_NEAR(result.x[0], 0.0, 1e-10);
  EXPECT_NEAR(result.x[1], 2.0, 1e-8);
}

TEST(Slsqp, RejectsMismatchedSizes) {
  SlsqpProblem problem = distance_to({1.0, 2.0});
  EXPECT_THROW(minimize_with_slsqp(problem, {1.0}), std::invalid_argument);
  problem.sums.push_back({0, 3, 1.0});
  EXPECT_THROW(minimize_with_slsqp(problem, {1.0, 1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::solvers
