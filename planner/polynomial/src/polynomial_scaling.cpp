#include "snapplan/planner/polynomial/polynomial_scaling.h"

#include <cmath>
#include <stdexcept>

namespace snapplan::planner {

Eigen::VectorXd scaled_coefficients(const LegendreBasis& basis, const Eigen::VectorXd& coefficients,
                                    double time_scale, double space_scale, double space_shift) {
  const int n = basis.coefficients();
  const int k = basis.minimized_derivative();
  Eigen::VectorXd c = coefficients;
  const double legendre_factor = space_scale * integer_power(time_scale, -k);
  for (int p = 0; p < n - k; ++p) c[p] *= legendre_factor;
  for (int j = 0; j < k; ++j) c[n - k + j] *= space_scale * integer_power(time_scale, -j);
  c[n - k] += space_shift;
  return c;
}

PiecewisePolynomial time_scaled(const PiecewisePolynomial& polynomial, double alpha, double origin) {
  if (!(alpha > 0.0) || !std::isfinite(alpha) || !std::isfinite(origin))
    throw std::invalid_argument("time_scaled: the time scale must be positive and finite");
  std::vector<double> knots = polynomial.knots();
  for (double& t : knots) t = origin + alpha * (t - origin);
  std::vector<Eigen::VectorXd> coefficients;
  for (int w = 0; w < polynomial.segment_count(); ++w)
    coefficients.push_back(
        scaled_coefficients(polynomial.basis(), polynomial.coefficients(w), alpha, 1.0, 0.0));
  return PiecewisePolynomial(polynomial.shared_basis(), std::move(knots), std::move(coefficients));
}

PiecewisePolynomial space_mapped(const PiecewisePolynomial& polynomial, double scale, double shift) {
  if (!std::isfinite(scale) || !std::isfinite(shift))
    throw std::invalid_argument("space_mapped: scale and shift must be finite");
  std::vector<Eigen::VectorXd> coefficients;
  for (int w = 0; w < polynomial.segment_count(); ++w)
    coefficients.push_back(
        scaled_coefficients(polynomial.basis(), polynomial.coefficients(w), 1.0, scale, shift));
  return PiecewisePolynomial(polynomial.shared_basis(), polynomial.knots(), std::move(coefficients));
}

}  // namespace snapplan::planner
