// Exact time and space scaling (polynomial/polynomial_scaling.h, thesis §6.2.1, §6.2.2): the
// scaled polynomial evaluated against the definition, x_α(origin + α(t − origin)) = x(t) with
// d-th derivatives scaled by α⁻ᵈ, and shift + scale·x; costs by α^{1−2k} and scale².
#include "snapplan/planner/polynomial/polynomial_scaling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace snapplan::planner {
namespace {

PiecewisePolynomial random_polynomial(int coefficients, int k, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  std::vector<Eigen::VectorXd> segments;
  for (int w = 0; w < 3; ++w) {
    Eigen::VectorXd c(coefficients);
    for (double& v : c) v = normal(rng);
    segments.push_back(c);
  }
  return PiecewisePolynomial(LegendreBasis::get(coefficients, k), {0.5, 1.0, 2.2, 3.0}, segments);
}

// Relative 1e-12: each coefficient is scaled with one rounding (α⁻ᵈ of 0.37 and 2.9 are
// exact to 1 ulp at these orders), evaluation adds a few more.
TEST(PolynomialScaling, TimeScalingIsTheChangeOfVariable) {
  std::mt19937 rng(5);
  for (int k : {2, 4}) {
    const PiecewisePolynomial x = random_polynomial(10, k, rng);
    for (double alpha : {0.37, 2.9}) {
      const double origin = 0.5;
      const PiecewisePolynomial scaled = time_scaled(x, alpha, origin);
      EXPECT_DOUBLE_EQ(scaled.start_time(), origin);
      EXPECT_NEAR(scaled.end_time(), origin + alpha * 2.5, 1e-15);
      for (int i = 0; i <= 40; ++i) {
        const double t = 0.5 + 2.5 * i / 40.0;
        for (int d = 0; d <= 4; ++d) {
          const double expected = std::pow(alpha, -d) * x.evaluate(t, d);
          EXPECT_NEAR(scaled.evaluate(origin + alpha * (t - origin), d), expected,
                      1e-12 * (1.0 + std::abs(expected)))
              << "k " << k << " alpha " << alpha << " t " << t << " d " << d;
        }
      }
      EXPECT_NEAR(scaled.cost(), std::pow(alpha, 1 - 2 * k) * x.cost(), 1e-12 * scaled.cost());
    }
  }
}

TEST(PolynomialScaling, SpaceMapIsShiftPlusScale) {
  std::mt19937 rng(6);
  const PiecewisePolynomial x = random_polynomial(12, 4, rng);
  for (double scale : {-1.5, 0.25}) {
    const PiecewisePolynomial mapped = space_mapped(x, scale, 3.0);
    for (int i = 0; i <= 40; ++i) {
      const double t = 0.5 + 2.5 * i / 40.0;
      for (int d = 0; d <= 4; ++d) {
        const double expected = (d == 0 ? 3.0 : 0.0) + scale * x.evaluate(t, d);
        EXPECT_NEAR(mapped.evaluate(t, d), expected, 1e-12 * (1.0 + std::abs(expected)));
      }
    }
    EXPECT_NEAR(mapped.cost(), scale * scale * x.cost(), 1e-12 * mapped.cost());
  }
}

TEST(PolynomialScaling, RejectsNonPositiveOrNonFiniteScales) {
  std::mt19937 rng(7);
  const PiecewisePolynomial x = random_polynomial(10, 4, rng);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double alpha : {0.0, -1.0, nan, std::numeric_limits<double>::infinity()})
    EXPECT_THROW(time_scaled(x, alpha, 0.0), std::invalid_argument) << alpha;
  EXPECT_THROW(time_scaled(x, 1.0, nan), std::invalid_argument);
  EXPECT_THROW(space_mapped(x, nan, 0.0), std::invalid_argument);
  EXPECT_THROW(space_mapped(x, 1.0, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::planner
