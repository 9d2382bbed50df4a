#include "snapplan/planner/polynomial/piecewise_polynomial.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace snapplan::planner {

PiecewisePolynomial::PiecewisePolynomial(std::shared_ptr<const LegendreBasis> basis,
                                         std::vector<double> knots, std::vector<Eigen::VectorXd> coefficients)
    : basis_(std::move(basis)), knots_(std::move(knots)), coefficients_(std::move(coefficients)) {
  if (!basis_) throw std::invalid_argument("PiecewisePolynomial: no basis");
  if (knots_.size() < 2 || coefficients_.size() + 1 != knots_.size())
    throw std::invalid_argument("PiecewisePolynomial: need m+1 knots for m >= 1 segments");
  for (size_t i = 0; i < knots_.size(); ++i) {
    if (!std::isfinite(knots_[i])) throw std::invalid_argument("PiecewisePolynomial: non-finite knot");
    if (i > 0 && !(knots_[i] > knots_[i - 1]))
      throw std::invalid_argument("PiecewisePolynomial: knots must increase strictly");
  }
  for (const auto& c : coefficients_) {
    if (c.size() != basis_->coefficients())
      throw std::invalid_argument("PiecewisePolynomial: segment has " + std::to_string(c.size()) +
                                  " coefficients, basis needs " + std::to_string(basis_->coefficients()));
    if (!c.allFinite()) throw std::invalid_argument("PiecewisePolynomial: non-finite coefficient");
  }
}

int PiecewisePolynomial::segment_at(double time) const {
  if (!(time >= knots_.front() && time <= knots_.back()))
    throw std::out_of_range("PiecewisePolynomial: time " + std::to_string(time) + " outside [" +
                            std::to_string(knots_.front()) + ", " + std::to_string(knots_.back()) + "]");
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), time);
  const int segment = static_cast<int>(it - knots_.begin()) - 1;
  return std::min(segment, segment_count() - 1);
}

double PiecewisePolynomial::evaluate_segment(int segment, double local_time, int derivative) const {
  double values[32];
  basis_->evaluate(local_time, duration(segment), derivative, values);
  const Eigen::VectorXd& c = coefficients_[segment];
  double sum = 0.0;
  for (int i = 0; i < c.size(); ++i) sum += c[i] * values[i];
  return sum;
}

double PiecewisePolynomial::evaluate(double time, int derivative) const {
  const int segment = segment_at(time);
  return evaluate_segment(segment, time - knots_[segment], derivative);
}

Eigen::VectorXd PiecewisePolynomial::legendre_series(int segment, int derivative) const {
  const int n = basis_->coefficients();
  Eigen::MatrixXd series(n, derivative + 1);
  legendre_series_through(segment, derivative, series.data());
  return series.col(derivative);
}

void PiecewisePolynomial::legendre_series_through(int segment, int max_derivative, double* out) const {
  const int n = basis_->coefficients();
  basis_->legendre_series(coefficients_[segment].data(), duration(segment), out);
  const double rate = 2.0 / duration(segment);  // dτ/ds
  for (int d = 1; d <= max_derivative; ++d) {
    double* series = out + static_cast<size_t>(d) * n;
    for (int q = 0; q < n; ++q) series[q] = out[static_cast<size_t>(d - 1) * n + q] * rate;
    differentiate_legendre_series(series, n);
  }
}

Eigen::VectorXd PiecewisePolynomial::monomial_coefficients(int segment) const {
  // Taylor expansion at the segment start: a_j = x⁽ʲ⁾(t_w) / j!, exact for degree n−1.
  const int n = basis_->coefficients();
  Eigen::VectorXd a(n);
  double factorial = 1.0;
  for (int j = 0; j < n; ++j) {
    if (j > 0) factorial *= j;
    a[j] = evaluate_segment(segment, 0.0, j) / factorial;
  }
  return a;
}

namespace {

void compute_gauss_legendre(int count, std::vector<double>& nodes, std::vector<double>& weights) {
  nodes.resize(count);
  weights.resize(count);
  std::vector<double> values(count + 1);
  for (int i = 0; i < count; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (count + 0.5));  // Tricomi's guess
    double derivative = 1.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      legendre_values(x, count + 1, values.data());
      // L'_n(x) = n (x L_n − L_{n−1}) / (x² − 1)
      derivative = count * (x * values[count] - values[count - 1]) / (x * x - 1.0);
      const double step = values[count] / derivative;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    legendre_values(x, count + 1, values.data());
    derivative = count * (x * values[count] - values[count - 1]) / (x * x - 1.0);
    nodes[i] = x;
    weights[i] = 2.0 / ((1.0 - x * x) * derivative * derivative);
  }
}

}  // namespace

// Rules up to 64 points are computed once (thread-safe static initialisation) and copied:
// every segment projection and quadrature asks for one.
void gauss_legendre(int count, std::vector<double>& nodes, std::vector<double>& weights) {
  constexpr int kCached = 64;
  static const std::vector<std::pair<std::vector<double>, std::vector<double>>> rules = [] {
    std::vector<std::pair<std::vector<double>, std::vector<double>>> r(kCached + 1);
    for (int n = 1; n <= kCached; ++n) compute_gauss_legendre(n, r[n].first, r[n].second);
    return r;
  }();
  if (count >= 1 && count <= kCached) {
    nodes = rules[count].first;
    weights = rules[count].second;
  } else {
    compute_gauss_legendre(count, nodes, weights);
  }
}

Eigen::VectorXd PiecewisePolynomial::from_monomial(const LegendreBasis& basis, double duration,
                                                   const Eigen::VectorXd& monomial) {
  const int n = basis.coefficients();
  const int k = basis.minimized_derivative();
  if (monomial.size() > n)
    throw std::invalid_argument("from_monomial: " + std::to_string(monomial.size()) +
                                " power-basis coefficients exceed the basis size " + std::to_string(n));
  Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
  a.head(monomial.size()) = monomial;
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  // The last k coefficients are the Taylor coefficients at s = 0.
  for (int j = 0; j < k; ++j) c[n - k + j] = a[j];
  // The first n−k are the Legendre coefficients of x⁽ᵏ⁾(τ), a polynomial of degree n−k−1:
  // c_p = (2p+1)/2 ∫_{−1}^{1} x⁽ᵏ⁾ L_p dτ, by Gauss–Legendre quadrature with n points.
  std::vector<double> nodes, weights;
  gauss_legendre(n, nodes, weights);
  std::vector<double> legendre(n);
  for (size_t q = 0; q < nodes.size(); ++q) {
    const double s = 0.5 * (nodes[q] + 1.0) * duration;
    double kth = 0.0;  // dᵏ/dsᵏ Σ a_j s^j
    for (int j = k; j < n; ++j) {
      double term = a[j] * std::pow(s, j - k);
      for (int i = j - k + 1; i <= j; ++i) term *= i;
      kth += term;
    }
    legendre_values(nodes[q], n - k, legendre.data());
    for (int p = 0; p < n - k; ++p) c[p] += 0.5 * (2.0 * p + 1.0) * weights[q] * kth * legendre[p];
  }
  return c;
}

double PiecewisePolynomial::cost() const {
  double total = 0.0;
  for (int w = 0; w < segment_count(); ++w) {
    const Eigen::VectorXd weights = basis_->cost_weights(duration(w));
    total += (weights.array() * coefficients_[w].array().square()).sum();
  }
  return total;
}

double PiecewisePolynomial::integral_of_squared_derivative(int derivative) const {
  const int n = basis_->coefficients();
  std::vector<double> nodes, weights;
  gauss_legendre(n, nodes, weights);
  double total = 0.0;
  for (int w = 0; w < segment_count(); ++w) {
    const double T = duration(w);
    for (size_t q = 0; q < nodes.size(); ++q) {
      const double value = evaluate_segment(w, 0.5 * (nodes[q] + 1.0) * T, derivative);
      total += 0.5 * T * weights[q] * value * value;
    }
  }
  return total;
}

}  // namespace snapplan::planner
