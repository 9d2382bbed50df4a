// Power-basis helpers of the exports: evaluation, origin shift and the degree-7 refit,
// against closed forms and the refit's own optimality conditions.
#include "snapplan/planner/polynomial/monomial.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace snapplan::planner {
namespace {

TEST(Monomial, EvaluatesValuesAndDerivativesOfAKnownPolynomial) {
  const Eigen::VectorXd a = (Eigen::VectorXd(4) << 1.0, -2.0, 0.5, 3.0).finished();  // 1 − 2s + s²/2 + 3s³
  const double s = 0.7;
  EXPECT_NEAR(evaluate_monomial(a, s), 1 - 2 * s + 0.5 * s * s + 3 * s * s * s, 1e-15);
  EXPECT_NEAR(evaluate_monomial(a, s, 1), -2 + s + 9 * s * s, 1e-15);
  EXPECT_NEAR(evaluate_monomial(a, s, 2), 1 + 18 * s, 1e-15);
  EXPECT_NEAR(evaluate_monomial(a, s, 3), 18.0, 1e-15);
  EXPECT_EQ(evaluate_monomial(a, s, 4), 0.0);
}

TEST(Monomial, AShiftedPolynomialIsTheSamePolynomial) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coefficient(-3.0, 3.0), point(0.0, 2.0);
  Eigen::VectorXd a(10);
  for (auto& c : a) c = coefficient(random);
  const double shift = 1.3;
  const Eigen::VectorXd b = shifted_monomial(a, shift);
  for (int i = 0; i < 20; ++i) {
    const double u = point(random);
    // values up to ~3·2^9 ≈ 1500: 1e-11 relative to their size
    EXPECT_NEAR(evaluate_monomial(b, u), evaluate_monomial(a, u + shift), 2e-11 * 1500);
  }
}

// ∫₀ᵀ (p − q)² ds by dense trapezoid (independent of the refit's quadrature).
double squared_error(const Eigen::VectorXd& p, const Eigen::VectorXd& q, double duration) {
  const int n = 20000;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double s = duration * i / n, e = evaluate_monomial(p, s) - evaluate_monomial(q, s);
    sum += (i == 0 || i == n ? 0.5 : 1.0) * e * e;
  }
  return sum * duration / n;
}

TEST(Monomial, RefitReproducesAPolynomialOfTheTargetDegree) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(10);
  a.head(8) << 0.5, 1.0, -0.3, 0.2, 0.05, -0.01, 0.002, -0.0003;
  const Eigen::VectorXd fit = refit_monomial(a, 2.5, 8, 2);
  ASSERT_EQ(fit.size(), 8);
  for (int j = 0; j < 8; ++j) EXPECT_NEAR(fit[j], a[j], 1e-11 * std::max(1.0, std::abs(a[j])));
}

TEST(Monomial, RefitKeepsTheEndsAndIsTheConstrainedLeastSquaresOptimum) {
  Eigen::VectorXd a(10);
  a << 0.1, -0.4, 0.9, 0.3, -0.25, 0.12, -0.03, 0.004, -0.0009, 0.0002;
  const double duration = 3.0;
  const Eigen::VectorXd fit = refit_monomial(a, duration, 8, 2);
  for (int d = 0; d <= 2; ++d) {
    EXPECT_NEAR(evaluate_monomial(fit, 0.0, d), evaluate_monomial(a, 0.0, d), 1e-10);
    EXPECT_NEAR(evaluate_monomial(fit, duration, d), evaluate_monomial(a, duration, d), 1e-9);
  }
  // Any other degree-7 polynomial with the same end values differs from the fit by
  // s³ (T − s)³ (c₀ + c₁ s): moving along either direction only increases the L² error.
  const double best = squared_error(a, fit, duration);
  for (int direction = 0; direction < 2; ++direction)
    for (double step : {-1e-3, 1e-3}) {
      Eigen::VectorXd bump = Eigen::VectorXd::Zero(8);  // s³ (T − s)³ s^direction, expanded
      const double binomial[] = {1, -3, 3, -1};
      for (int k = 0; k <= 3; ++k) bump[3 + k + direction] += binomial[k] * std::pow(duration, 3 - k);
      const Eigen::VectorXd other = fit + step * bump;
      EXPECT_GT(squared_error(a, other, duration), best);
    }
}

TEST(Monomial, RefitRefusesTooFewCoefficients) {
  EXPECT_THROW(refit_monomial(Eigen::VectorXd::Ones(10), 1.0, 5, 2), std::invalid_argument);
  EXPECT_THROW(refit_monomial(Eigen::VectorXd::Ones(10), 0.0, 8, 2), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::planner
