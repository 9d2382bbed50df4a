#include "snapplan/planner/polynomial/monomial.h"

#include "snapplan/planner/polynomial/piecewise_polynomial.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace snapplan::planner {

namespace {

// d!/(d−k)!-style falling factorial j (j−1) … (j−d+1).
double falling(int j, int d) {
  double value = 1.0;
  for (int i = 0; i < d; ++i) value *= j - i;
  return value;
}

}  // namespace

double evaluate_monomial(const Eigen::VectorXd& a, double s, int derivative) {
  double value = 0.0;
  for (Eigen::Index j = a.size() - 1; j >= derivative; --j)
    value = value * s + a[j] * falling(static_cast<int>(j), derivative);
  return value;
}

Eigen::VectorXd shifted_monomial(const Eigen::VectorXd& a, double shift) {
  const Eigen::Index n = a.size();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    // b_k = p⁽ᵏ⁾(shift) / k!
    double factorial = 1.0;
    for (int i = 2; i <= k; ++i) factorial *= i;
    b[k] = evaluate_monomial(a, shift, static_cast<int>(k)) / factorial;
  }
  return b;
}

Eigen::VectorXd refit_monomial(const Eigen::VectorXd& a, double duration, int coefficients,
                               int matched_order) {
  const int m = 2 * (matched_order + 1);
  if (coefficients < m)
    throw std::invalid_argument("refit_monomial: too few coefficients for the end conditions");
  if (!(duration > 0.0)) throw std::invalid_argument("refit_monomial: the duration must be positive");
  // On u = s / T ∈ [0, 1]: p̂(u) = Σ a_j T^j u^j, so the refit is conditioned like the unit interval.
  const Eigen::Index n = a.size();
  Eigen::VectorXd unit(n);
  for (Eigen::Index j = 0; j < n; ++j) unit[j] = a[j] * std::pow(duration, static_cast<double>(j));
  // Quadrature exact for the product of degrees (n−1) + (coefficients−1).
  std::vector<double> nodes, weights;
  gauss_legendre(static_cast<int>(n + coefficients) / 2 + 1, nodes, weights);
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(coefficients, coefficients);
  Eigen::VectorXd moment = Eigen::VectorXd::Zero(coefficients);
  for (size_t q = 0; q < nodes.size(); ++q) {
    const double u = 0.5 * (nodes[q] + 1.0), w = 0.5 * weights[q];
    Eigen::VectorXd powers(coefficients);
    powers[0] = 1.0;
    for (int j = 1; j < coefficients; ++j) powers[j] = powers[j - 1] * u;
    gram += w * powers * powers.transpose();
    moment += w * evaluate_monomial(unit, u) * powers;
  }
  // End conditions: derivatives 0..matched_order at u = 0 and u = 1.
  Eigen::MatrixXd ends = Eigen::MatrixXd::Zero(m, coefficients);
  Eigen::VectorXd values(m);
  for (int d = 0; d <= matched_order; ++d) {
    ends(2 * d, d) = falling(d, d);
    values[2 * d] = evaluate_monomial(unit, 0.0, d);
    for (int j = d; j < coefficients; ++j) ends(2 * d + 1, j) = falling(j, d);
    values[2 * d + 1] = evaluate_monomial(unit, 1.0, d);
  }
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(coefficients + m, coefficients + m);
  kkt.topLeftCorner(coefficients, coefficients) = gram;
  kkt.topRightCorner(coefficients, m) = ends.transpose();
  kkt.bottomLeftCorner(m, coefficients) = ends;
  Eigen::VectorXd rhs(coefficients + m);
  rhs << moment, values;
  const Eigen::VectorXd solution = kkt.fullPivLu().solve(rhs);
  Eigen::VectorXd fitted(coefficients);
  for (int j = 0; j < coefficients; ++j) fitted[j] = solution[j] / std::pow(duration, static_cast<double>(j));
  return fitted;
}

}  // namespace snapplan::planner
