// Bernstein forms on sub-intervals, the ground of the continuous-time constraint rows: the
// interpolation map against its own inverse, and two independent routes to a segment's
// control points on [u0, u1] — integer Legendre→Bernstein tables with de Casteljau
// subdivision, and values at the interpolation nodes — for n_p up to 15.
#include "snapplan/planner/polynomial/bernstein.h"

#include <gtest/gtest.h>

#include <random>

namespace snapplan::planner {
namespace {

// Bernstein–Vandermonde of the nodes times the map is the identity to rounding. Tolerance:
// the map's condition (below 1e4 to degree 15) times machine epsilon, with margin.
TEST(ValuesToBernstein, InvertsTheBernsteinVandermondeMatrix) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coefficient(-1.0, 1.0);
  for (int degree = 0; degree <= 15; ++degree) {
    Eigen::VectorXd b(degree + 1);
    for (int k = 0; k <= degree; ++k) b[k] = coefficient(rng);
    const BernsteinPolynomial f(b);
    Eigen::VectorXd values(degree + 1);
    for (int j = 0; j <= degree; ++j) values[j] = f(interpolation_nodes(degree)[j]);
    const Eigen::VectorXd back = values_to_bernstein(degree) * values;
    EXPECT_LT((back - b).lpNorm<Eigen::Infinity>(), 1e-11) << "degree " << degree;
    EXPECT_DOUBLE_EQ(interpolation_nodes(degree).front(), degree == 0 ? 0.5 : 0.0);
  }
}

// sum_of_squares against the polynomials themselves: f0(u)² + f1(u)² + f2(u)², each by de
// Casteljau, at 101 points, degrees 0..31, coefficients ±1; relative 1e-13 of the sum's scale
// (3 (N + 1)² products of numbers ≤ 1 in both).
TEST(SumOfSquares, EqualsTheSquaresOfTheFactorsEverywhere) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> coefficient(-1.0, 1.0);
  for (int degree = 0; degree <= 31; ++degree) {
    Eigen::VectorXd f[3];
    for (Eigen::VectorXd& g : f) {
      g.resize(degree + 1);
      for (int k = 0; k <= degree; ++k) g[k] = coefficient(rng);
    }
    Eigen::VectorXd sum(2 * degree + 1);
    sum_of_squares(f[0].data(), f[1].data(), f[2].data(), degree, sum.data());
    const BernsteinPolynomial squared(sum), f0(f[0]), f1(f[1]), f2(f[2]);
    for (int i = 0; i <= 100; ++i) {
      const double u = i / 100.0, a = f0(u), b = f1(u), c = f2(u);
      EXPECT_NEAR(squared(u), a * a + b * b + c * c, 1e-13 * 3.0) << degree << " " << u;
    }
  }
}

TEST(Restricted, EvaluatesAsTheOriginalOnTheSubInterval) {
  const BernsteinPolynomial f(Eigen::VectorXd::LinSpaced(9, -2.0, 3.0).array().sin());
  const BernsteinPolynomial g = f.restricted(0.2, 0.65);
  for (double s : {0.0, 0.1, 0.5, 0.93, 1.0}) EXPECT_NEAR(g(s), f(0.2 + s * 0.45), 1e-14);
  EXPECT_THROW(f.restricted(0.5, 0.5), std::invalid_argument);
  EXPECT_THROW(f.restricted(-0.1, 0.5), std::invalid_argument);
}

// A random segment of n Legendre coefficients on a 1.7 s segment; its d-th derivative's
// control points on [u0, u1] by both routes.
TEST(Restricted, TwoRoutesToSubIntervalControlPointsAgreeUpToFifteenCoefficients) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coefficient(-1.0, 1.0), fraction(0.0, 1.0);
  for (int n = 2; n <= 15; ++n) {
    Eigen::VectorXd c(n);
    for (int i = 0; i < n; ++i) c[i] = coefficient(rng);
    const PiecewisePolynomial p(LegendreBasis::get(n, std::min(4, n - 1)), {0.3, 2.0}, {c});
    for (int d = 0; d < std::min(n, 4); ++d) {
      double u0 = fraction(rng), u1 = fraction(rng);
      if (u0 > u1) std::swap(u0, u1);
      if (u1 - u0 < 1e-3) u1 = std::min(1.0, u0 + 0.1);
      const BernsteinPolynomial exact = BernsteinPolynomial::from_segment(p, 0, d).restricted(u0, u1);
      const int degree = n - 1 - d;
      Eigen::VectorXd values(degree + 1);
      for (int j = 0; j <= degree; ++j)
        values[j] = p.evaluate_segment(0, 1.7 * (u0 + (u1 - u0) * interpolation_nodes(degree)[j]), d);
      // from_segment keeps degree n − 1 for every derivative: compare in that degree.
      const Eigen::VectorXd interpolated =
          BernsteinPolynomial(values_to_bernstein(degree) * values).elevated(n - 1).coefficients();
      const double scale = std::max(1.0, exact.coefficients().lpNorm<Eigen::Infinity>());
      EXPECT_LT((interpolated - exact.coefficients()).lpNorm<Eigen::Infinity>(), 1e-9 * scale)
          << "n = " << n << ", d = " << d << " on [" << u0 << ", " << u1 << "]";
    }
  }
}

}  // namespace
}  // namespace snapplan::planner
