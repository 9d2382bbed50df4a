// The Legendre basis (legendre_basis.h) against independent references: std::legendre
// (C++17 special functions), finite differences, Gauss quadrature and power-basis algebra.
#include "snapplan/planner/polynomial/legendre_basis.h"
#include "snapplan/planner/polynomial/piecewise_polynomial.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace snapplan::planner {
namespace {

struct BasisCase {
  int n;
  int k;
  friend void PrintTo(const BasisCase& c, std::ostream* out) { *out << "n=" << c.n << " k=" << c.k; }
};

class LegendreBasisTest : public ::testing::TestWithParam<BasisCase> {};

// One segment [start, start + T] with standard normal coefficients drawn from `seed`.
PiecewisePolynomial random_segment(int n, int k, unsigned seed, double start, double T) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::VectorXd c(n);
  for (int i = 0; i < n; ++i) c[i] = normal(rng);
  return PiecewisePolynomial(LegendreBasis::get(n, k), {start, start + T}, {c});
}

// dᵏP_p/dsᵏ is L_p(τ): compared with the standard library's Legendre polynomials.
// Tolerance 1e-12: both are O(1) values computed by short recurrences.
TEST_P(LegendreBasisTest, KthDerivativeIsLegendrePolynomial) {
  const auto [n, k] = GetParam();
  const auto basis = LegendreBasis::get(n, k);
  const double T = 1.7;
  for (double s : {0.0, 0.2, 0.85, 1.3, 1.7}) {
    const Eigen::RowVectorXd row = basis->row(s, T, k);
    const double tau = 2.0 * s / T - 1.0;
    for (int p = 0; p < n - k; ++p) EXPECT_NEAR(row[p], std::legendre(p, tau), 1e-12) << "p=" << p;
    for (int j = 0; j < k; ++j) EXPECT_EQ(row[n - k + j], 0.0);  // kth derivative of s^j, j<k
  }
}

// The Legendre functions vanish with their first k−1 derivatives at the segment start, and
// the monomials are s^j: the last k coefficients are the Taylor coefficients at t₀.
TEST_P(LegendreBasisTest, StartConditionsAndMonomials) {
  const auto [n, k] = GetParam();
  const auto basis = LegendreBasis::get(n, k);
  for (int d = 0; d < k; ++d) {
    const Eigen::RowVectorXd row = basis->row(0.0, 2.3, d);
    for (int p = 0; p < n - k; ++p) EXPECT_NEAR(row[p], 0.0, 1e-15);
    for (int j = 0; j < k; ++j) EXPECT_EQ(row[n - k + j], j == d ? std::tgamma(d + 1.0) : 0.0);
  }
  EXPECT_NEAR(basis->row(0.5, 2.3, 0)[n - 1], std::pow(0.5, k - 1), 1e-15);
}

// Each derivative row is the derivative of the row below it: the five-point central
// difference with h = 2.5e-4 has truncation error h⁴|f⁽⁵⁾|/30 (≲ 1e-9 here, where |f⁽⁵⁾|
// reaches ~1e7 for n = 15) and rounding error ~1.5 ε_eval |f| / h with ε_eval ≲ 1e-13
// (cancellation inside the series), hence the tolerance 1e-8 (1 + |f'|) + 1e-9 |f|.
TEST_P(LegendreBasisTest, DerivativesMatchFiniteDifferences) {
  const auto [n, k] = GetParam();
  const auto basis = LegendreBasis::get(n, k);
  const double T = 1.3, h = 2.5e-4;
  for (int d = 0; d + 1 < n; ++d)
    for (double s : {0.3, 0.9}) {
      const Eigen::RowVectorXd derivative = basis->row(s, T, d + 1);
      const Eigen::RowVectorXd value = basis->row(s, T, d);
      const Eigen::RowVectorXd difference = (basis->row(s - 2 * h, T, d) - 8 * basis->row(s - h, T, d) +
                                             8 * basis->row(s + h, T, d) - basis->row(s + 2 * h, T, d)) /
                                            (12 * h);
      for (int i = 0; i < n; ++i)
        EXPECT_NEAR(difference[i], derivative[i],
                    1e-8 * (1.0 + std::abs(derivative[i])) + 1e-9 * std::abs(value[i]))
            << "d=" << d << " i=" << i;
    }
}

// The diagonal cost equals an exact quadrature of the squared kth derivative, for random
// coefficients (relative 1e-13: both are sums of O(n) rounded terms).
TEST_P(LegendreBasisTest, DiagonalCostEqualsQuadrature) {
  const auto [n, k] = GetParam();
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::vector<Eigen::VectorXd> c(3, Eigen::VectorXd(n));
  for (auto& v : c)
    for (int i = 0; i < n; ++i) v[i] = normal(rng);
  const PiecewisePolynomial poly(LegendreBasis::get(n, k), {0.0, 0.4, 1.9, 2.5}, c);
  EXPECT_NEAR(poly.cost(), poly.integral_of_squared_derivative(k), 1e-13 * poly.cost());
}

// Monomial export: evaluating Σ a_j s^j equals the Legendre evaluation, and converting back
// returns the coefficients (relative 1e-11: conversion sums terms up to ~1e3 times larger).
TEST_P(LegendreBasisTest, MonomialRoundTrip) {
  const auto [n, k] = GetParam();
  const double T = 0.8;
  const PiecewisePolynomial poly = random_segment(n, k, 11, 1.0, T);
  const Eigen::VectorXd& c = poly.coefficients(0);
  const Eigen::VectorXd a = poly.monomial_coefficients(0);
  for (double s : {0.0, 0.1, 0.5, 0.8}) {
    double horner = 0.0;
    for (int j = n - 1; j >= 0; --j) horner = horner * s + a[j];
    EXPECT_NEAR(horner, poly.evaluate(1.0 + s), 1e-11 * (1.0 + c.lpNorm<Eigen::Infinity>()));
  }
  const Eigen::VectorXd back = PiecewisePolynomial::from_monomial(poly.basis(), T, a);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(back[i], c[i], 1e-10 * (1.0 + std::abs(c[i]))) << i;
}

// The Legendre series of every derivative (exact conversion, then the O(n) differentiation
// recurrence), summed with the standard library's Legendre polynomials, equals the basis's
// own evaluation at five times; relative 1e-11 of the derivative's scale (its largest
// |value| over the times, +1): both sum O(n) terms whose size grows with the derivative.
TEST_P(LegendreBasisTest, SeriesOfEveryDerivativeMatchesEvaluation) {
  const auto [n, k] = GetParam();
  const double T = 1.4;
  const PiecewisePolynomial poly = random_segment(n, k, 5, 0.5, T);
  Eigen::MatrixXd series(n, n);
  poly.legendre_series_through(0, n - 1, series.data());
  for (int d = 0; d < n; ++d) {
    double scale = 1.0;
    for (double s : {0.0, 0.3, 0.7, 1.1, 1.4})
      scale = std::max(scale, std::abs(poly.evaluate_segment(0, s, d)));
    for (double s : {0.0, 0.3, 0.7, 1.1, 1.4}) {
      double sum = 0.0;
      for (int q = 0; q < n; ++q) sum += series(q, d) * std::legendre(q, 2.0 * s / T - 1.0);
      EXPECT_NEAR(sum, poly.evaluate_segment(0, s, d), 1e-11 * scale) << "d=" << d << " s=" << s;
    }
    EXPECT_EQ(poly.legendre_series(0, d), series.col(d));
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, LegendreBasisTest,
                         ::testing::Values(BasisCase{8, 4}, BasisCase{10, 4}, BasisCase{15, 4},
                                           BasisCase{10, 2}, BasisCase{9, 3}, BasisCase{12, 5}));

TEST(LegendreBasis, RejectsImpossibleSizes) {
  EXPECT_THROW(LegendreBasis::get(4, 4), std::invalid_argument);
  EXPECT_THROW(LegendreBasis::get(10, 0), std::invalid_argument);
  EXPECT_THROW(LegendreBasis::get(33, 4), std::invalid_argument);
}

TEST(PiecewisePolynomial, KnotConventionAndDomain) {
  const auto basis = LegendreBasis::get(9, 4);
  Eigen::VectorXd first = Eigen::VectorXd::Zero(9), second = Eigen::VectorXd::Zero(9);
  first[5] = 1.0;   // x = 1 on the first segment (constant monomial)
  second[5] = 2.0;  // x = 2 on the second
  const PiecewisePolynomial poly(basis, {0.0, 1.0, 2.0}, {first, second});
  EXPECT_EQ(poly.evaluate(0.5), 1.0);
  EXPECT_EQ(poly.evaluate(1.0), 2.0);  // a knot belongs to the segment that starts there
  EXPECT_EQ(poly.evaluate(2.0), 2.0);  // the end belongs to the last segment
  EXPECT_THROW(poly.evaluate(2.0 + 1e-9), std::out_of_range);
  EXPECT_THROW(PiecewisePolynomial(basis, {0.0, 0.0}, {first}), std::invalid_argument);
  EXPECT_THROW(PiecewisePolynomial(basis, {0.0, 1.0}, {Eigen::VectorXd::Zero(8)}), std::invalid_argument);
}

TEST(GaussLegendre, IntegratesPolynomialsExactly) {
  std::vector<double> nodes, weights;
  gauss_legendre(6, nodes, weights);  // exact to degree 11
  for (int degree = 0; degree <= 11; ++degree) {
    double sum = 0.0;
    for (size_t i = 0; i < nodes.size(); ++i) sum += weights[i] * std::pow(nodes[i], degree);
    const double exact = degree % 2 == 1 ? 0.0 : 2.0 / (degree + 1);
    EXPECT_NEAR(sum, exact, 1e-14) << degree;
  }
}

}  // namespace
}  // namespace snapplan::planner
