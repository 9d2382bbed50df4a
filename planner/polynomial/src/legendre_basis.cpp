#include "snapplan/planner/polynomial/legendre_basis.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

namespace snapplan::planner {

namespace {

// The recurrence's factors (2p+1)/(p+1) and p/(p+1) for p < 64 (every basis, and quadrature
// rules up to 64 points): a multiplication per term where a division would sit on the
// recurrence's critical path (it is the inner loop of every evaluation of a plan). The same
// for the derivative's recurrence, 1/(2p+5).
constexpr int kTabulated = 64;
struct RecurrenceFactors {
  double rise[kTabulated], fall[kTabulated], derivative[kTabulated];
  constexpr RecurrenceFactors() : rise(), fall(), derivative() {
    for (int p = 0; p < kTabulated; ++p) {
      rise[p] = (2.0 * p + 1.0) / (p + 1.0);
      fall[p] = p / (p + 1.0);
      derivative[p] = 1.0 / (2.0 * p + 5.0);
    }
  }
};
constexpr RecurrenceFactors kRecurrence;

}  // namespace

void legendre_values(double tau, int count, double* values) {
  if (count > 0) values[0] = 1.0;
  if (count > 1) values[1] = tau;
  const int tabulated = std::min(count - 1, kTabulated);
  int p = 1;
  for (; p < tabulated; ++p)
    values[p + 1] = kRecurrence.rise[p] * tau * values[p] - kRecurrence.fall[p] * values[p - 1];
  for (; p + 1 < count; ++p)
    values[p + 1] = ((2.0 * p + 1.0) * tau * values[p] - p * values[p - 1]) / (p + 1.0);
}

double integer_power(double x, int e) {
  double result = 1.0;
  for (int i = 0; i < (e < 0 ? -e : e); ++i) result *= x;
  return e < 0 ? 1.0 / result : result;
}

namespace {

// dᵈ/dsᵈ sʲ = j!/(j−d)! s^{j−d} for j = 0..k−1, into values[j].
void monomial_derivatives(int k, double s, int derivative, double* values) {
  for (int j = 0; j < k; ++j) {
    double value = 0.0;
    if (j >= derivative) {
      value = integer_power(s, j - derivative);
      for (int i = j - derivative + 1; i <= j; ++i) value *= i;
    }
    values[j] = value;
  }
}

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

}  // namespace

void differentiate_legendre_series(double* series, int count) {
  double next = 0.0, after = 0.0, after_next = 0.0;  // a_{p+1}, b_{p+1}, b_{p+2}
  for (int p = count - 1; p >= 0; --p) {
    const double a = series[p];
    const double b = (2.0 * p + 1.0) * (next + after_next * (p < kTabulated ? kRecurrence.derivative[p]
                                                                            : 1.0 / (2.0 * p + 5.0)));
    series[p] = b;
    next = a;
    after_next = after;
    after = b;
  }
}

LegendreBasis::LegendreBasis(int coefficients, int minimized_derivative)
    : coefficients_(coefficients), minimized_derivative_(minimized_derivative) {
  series_.resize(legendre_count());
  for (int p = 0; p < legendre_count(); ++p) {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(p + 1);
    f[p] = 1.0;
    for (int i = 0; i < minimized_derivative_; ++i) f = integrate_series(f);
    series_[p].push_back(f);
    for (int d = 1; d < coefficients_; ++d) {
      Eigen::VectorXd derivative = series_[p].back();
      differentiate_legendre_series(derivative.data(), static_cast<int>(derivative.size()));
      series_[p].push_back(std::move(derivative));
    }
  }
  // (1 + τ)ʲ⁺¹ = (1 + τ)(1 + τ)ʲ, with τ L_q = ((q+1) L_{q+1} + q L_{q−1}) / (2q+1).
  monomial_series_.push_back(Eigen::VectorXd::Ones(1));
  for (int j = 1; j < minimized_derivative_; ++j) {
    const Eigen::VectorXd& f = monomial_series_.back();
    Eigen::VectorXd g = Eigen::VectorXd::Zero(j + 1);
    g.head(j) = f;
    for (int q = 0; q < f.size(); ++q) {
      g[q + 1] += f[q] * (q + 1.0) / (2.0 * q + 1.0);
      if (q > 0) g[q - 1] += f[q] * q / (2.0 * q + 1.0);
    }
    monomial_series_.push_back(std::move(g));
  }
  for (int side = 0; side < 2; ++side) {
    boundary_[side].assign(coefficients_, std::vector<double>(legendre_count(), 0.0));
    for (int d = 0; d < coefficients_; ++d)
      for (int p = 0; p < legendre_count(); ++p) {
        const Eigen::VectorXd& f = series_[p][d];
        double sum = 0.0;  // L_q(1) = 1, L_q(−1) = (−1)^q
        for (int q = 0; q < f.size(); ++q) sum += (side == 1 || q % 2 == 0) ? f[q] : -f[q];
        boundary_[side][d][p] = sum;
      }
  }
}

std::shared_ptr<const LegendreBasis> LegendreBasis::get(int coefficients, int minimized_derivative) {
  if (minimized_derivative < 1 || coefficients <= minimized_derivative || coefficients > 32)
    throw std::invalid_argument(
        "LegendreBasis: need 1 <= k < n <= 32, got n = " + std::to_string(coefficients) +
        ", k = " + std::to_string(minimized_derivative));
  static std::mutex mutex;
  static std::map<std::pair<int, int>, std::shared_ptr<const LegendreBasis>> cache;
  std::lock_guard lock(mutex);
  auto& entry = cache[{coefficients, minimized_derivative}];
  if (!entry) entry.reset(new LegendreBasis(coefficients, minimized_derivative));
  return entry;
}

void LegendreBasis::evaluate(double local_time, double duration, int derivative, double* values) const {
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
  const double factor = integer_power(0.5 * duration, k - derivative);
  for (int p = 0; p < n - k; ++p) {
    const Eigen::VectorXd& s = series_[p][derivative];
    double sum = 0.0;
    for (int q = 0; q < s.size(); ++q) sum += s[q] * legendre[q];
    values[p] = factor * sum;
  }
  monomial_derivatives(k, local_time, derivative, values + (n - k));
}

void LegendreBasis::evaluate_at_boundary(bool at_end, double duration, int derivative, double* values) const {
  const int n = coefficients_;
  const int k = minimized_derivative_;
  if (derivative >= n) {
    for (int i = 0; i < n; ++i) values[i] = 0.0;
    return;
  }
  const double factor = integer_power(0.5 * duration, k - derivative);
  const std::vector<double>& sums = boundary_[at_end ? 1 : 0][derivative];
  for (int p = 0; p < n - k; ++p) values[p] = factor * sums[p];
  monomial_derivatives(k, at_end ? duration : 0.0, derivative, values + (n - k));
}

void LegendreBasis::boundary_duration_derivative(bool at_end, double duration, int derivative,
                                                 double* values) const {
  const int n = coefficients_;
  const int k = minimized_derivative_;
  if (derivative >= n) {
    for (int i = 0; i < n; ++i) values[i] = 0.0;
    return;
  }
  // d/dT (T/2)^{k−d} = (k−d)/2 · (T/2)^{k−d−1}; the sums at τ = ∓1 do not depend on T.
  const double factor = 0.5 * (k - derivative) * integer_power(0.5 * duration, k - derivative - 1);
  const std::vector<double>& sums = boundary_[at_end ? 1 : 0][derivative];
  for (int p = 0; p < n - k; ++p) values[p] = factor * sums[p];
  // d/dT of j!/(j−d)! T^{j−d} at the end; the start values of the monomials are constants.
  for (int j = 0; j < k; ++j) {
    double value = 0.0;
    if (at_end && j > derivative) {
      value = (j - derivative) * integer_power(duration, j - derivative - 1);
      for (int i = j - derivative + 1; i <= j; ++i) value *= i;
    }
    values[n - k + j] = value;
  }
}

void LegendreBasis::legendre_series(const double* coefficients, double duration, double* series) const {
  const int n = coefficients_, k = minimized_derivative_;
  for (int q = 0; q < n; ++q) series[q] = 0.0;
  const double factor = integer_power(0.5 * duration, k);
  for (int p = 0; p < n - k; ++p) {
    const Eigen::VectorXd& f = series_[p][0];
    const double c = factor * coefficients[p];
    for (int q = 0; q < f.size(); ++q) series[q] += c * f[q];
  }
  double power = 1.0;  // (T/2)ʲ
  for (int j = 0; j < k; ++j, power *= 0.5 * duration) {
    const Eigen::VectorXd& f = monomial_series_[j];
    const double c = power * coefficients[n - k + j];
    for (int q = 0; q < f.size(); ++q) series[q] += c * f[q];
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
