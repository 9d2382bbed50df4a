#include "snapplan/planner/legendre_basis.h"

#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

namespace snapplan::planner {

void legendre_values(double tau, int count, double* values) {
  if (count > 0) values[0] = 1.0;
  if (count > 1) values[1] = tau;
  for (int p = 1; p + 1 < count; ++p)
    values[p + 1] = ((2.0 * p + 1.0) * tau * values[p] - p * values[p - 1]) / (p + 1.0);
}

namespace {

// (J f)(τ) = ∫_{−1}^{τ} f for a Legendre series f; the result vanishes at τ = −1.
Eigen::VectorXd integrate_series(const Eigen::VectorXd& f) {
  Eigen::VectorXd result = Eigen::VectorXd::Zero(f.size() + 1);
  for (int p = 0; p < f.size(); ++p) {
    if (p == 0) {
      result[0] += f[0];
      result[1] += f[0];
    } else {
      result[p + 1] += f[p] / (2.0 * p + 1.0);
      result[p - 1] -= f[p] / (2.0 * p + 1.0);
    }
  }
  return result;
}

// d/dτ of a Legendre series: L'_m = Σ_{p < m, m−p odd} (2p+1) L_p.
Eigen::VectorXd differentiate_series(const Eigen::VectorXd& f) {
  Eigen::VectorXd result = Eigen::VectorXd::Zero(f.size());
  for (int m = 1; m < f.size(); ++m)
    for (int p = m - 1; p >= 0; p -= 2) result[p] += (2.0 * p + 1.0) * f[m];
  return result;
}

}  // namespace

LegendreBasis::LegendreBasis(int coefficients, int minimized_derivative)
    : coefficients_(coefficients), minimized_derivative_(minimized_derivative) {
  series_.resize(legendre_count());
  for (int p = 0; p < legendre_count(); ++p) {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(p + 1);
    f[p] = 1.0;
    for (int i = 0; i < minimized_derivative_; ++i) f = integrate_series(f);
    series_[p].push_back(f);
    for (int d = 1; d < coefficients_; ++d) series_[p].push_back(differentiate_series(series_[p].back()));
  }
}

std::shared_ptr<const LegendreBasis> LegendreBasis::get(int coefficients, int minimized_derivative) {
  if (minimized_derivative < 1 || coefficients <= minimized_derivative || coefficients > 32)
    throw std::invalid_argument("LegendreBasis: need 1 <= k < n <= 32, got n = " +
                                std::to_string(coefficients) +
                                ", k = " + std::to_string(minimized_derivative));
  static std::mutex mutex;
  static std::map<std::pair<int, int>, std::shared_ptr<const LegendreBasis>> cache;
  std::lock_guard lock(mutex);
  auto& entry = cache[{coefficients, minimized_derivative}];
  if (!entry) entry.reset(new LegendreBasis(coefficients, minimized_derivative));
  return entry;
}

void LegendreBasis::evaluate(double local_time, double duration, int derivative,
                             double* values) const {
  const int n = coefficients_;
  const int k = minimized_derivative_;
  if (derivative >= n) {
    for (int i = 0; i < n; ++i) values[i] = 0.0;
    return;
  }
  const double tau = 2.0 * local_time / duration - 1.0;
  double legendre[32];  // n ≤ 32, checked by get()
  legendre_values(tau, n, legendre);
  // dᵈ/dsᵈ P_p(s) = (T/2)^{k−d} (dᵈ/dτᵈ Jᵏ L_p)(τ)
  const double factor = std::pow(0.5 * duration, k - derivative);
  for (int p = 0; p < n - k; ++p) {
    const Eigen::VectorXd& s = series_[p][derivative];
    double sum = 0.0;
    for (int q = 0; q < s.size(); ++q) sum += s[q] * legendre[q];
    values[p] = factor * sum;
  }
  for (int j = 0; j < k; ++j) {  // dᵈ/dsᵈ sʲ = j!/(j−d)! s^{j−d}
    double value = 0.0;
    if (j >= derivative) {
      value = std::pow(local_time, j - derivative);
      for (int i = j - derivative + 1; i <= j; ++i) value *= i;
    }
    values[n - k + j] = value;
  }
}

Eigen::RowVectorXd LegendreBasis::row(double local_time, double duration, int derivative) const {
  Eigen::RowVectorXd values(coefficients_);
  evaluate(local_time, duration, derivative, values.data());
  return values;
}

Eigen::VectorXd LegendreBasis::cost_weights(double duration) const {
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(coefficients_);
  for (int p = 0; p < legendre_count(); ++p) weights[p] = duration / (2.0 * p + 1.0);
  return weights;
}

}  // namespace snapplan::planner
