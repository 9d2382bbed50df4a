#include "reference_min_snap.h"

#include <Eigen/Dense>

#include <cmath>

namespace snapplan::testing {

namespace {

using Matrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
using Vector = Eigen::Matrix<long double, Eigen::Dynamic, 1>;

long double falling_factorial(int i, int d) {  // i (i−1) … (i−d+1)
  long double value = 1.0L;
  for (int r = 0; r < d; ++r) value *= (i - r);
  return value;
}

// d/dt^d of u^i at u, for a segment of duration T: i!/(i−d)! u^{i−d} / T^d.
long double power_derivative(int i, int d, long double u, long double T) {
  if (d > i) return 0.0L;
  return falling_factorial(i, d) * std::pow(u, static_cast<long double>(i - d)) /
         std::pow(T, static_cast<long double>(d));
}

}  // namespace

long double ReferenceSolution::evaluate(double t, int derivative) const {
  size_t w = 0;
  while (w + 2 < times.size() && t >= times[w + 1]) ++w;
  const long double T = times[w + 1] - times[w];
  const long double u = (t - times[w]) / T;
  long double sum = 0.0L;
  for (size_t i = 0; i < coefficients[w].size(); ++i)
    sum += coefficients[w][i] * power_derivative(static_cast<int>(i), derivative, u, T);
  return sum;
}

ReferenceQp reference_qp(const std::vector<double>& times, const std::vector<planner::FixedValues>& fixed,
                         int n, int k) {
  const int m = static_cast<int>(times.size()) - 1;
  const int variables = m * n;
  // Cost: ∫_0^T (dᵏx/dtᵏ)² dt = T^{1−2k} Σ_{i,l ≥ k} a_i a_l i!/(i−k)! l!/(l−k)! / (i+l−2k+1).
  Matrix hessian = Matrix::Zero(variables, variables);
  for (int w = 0; w < m; ++w) {
    const long double T = times[w + 1] - times[w];
    const long double factor = std::pow(T, static_cast<long double>(1 - 2 * k));
    for (int i = k; i < n; ++i)
      for (int l = k; l < n; ++l)
        hessian(w * n + i, w * n + l) =
            2.0L * factor * falling_factorial(i, k) * falling_factorial(l, k) / (i + l - 2 * k + 1);
  }
  ReferenceQp qp;
  std::vector<Vector>& rows = qp.rows;
  std::vector<long double>& values = qp.values;
  auto end_row = [&](int w, bool at_end, int d, long double sign, Vector& row) {
    const long double T = times[w + 1] - times[w];
    for (int i = 0; i < n; ++i) row[w * n + i] += sign * power_derivative(i, d, at_end ? 1.0L : 0.0L, T);
  };
  const int highest = std::max(k, planner::kMaxFixedOrder);
  for (int i = 0; i <= m; ++i)
    for (int d = 0; d <= highest; ++d) {
      const bool is_fixed = d <= planner::kMaxFixedOrder && fixed[i][d].has_value();
      if (is_fixed) {
        for (int side = 0; side < 2; ++side) {
          const int w = side == 0 ? i - 1 : i;
          if (w < 0 || w >= m) continue;
          Vector row = Vector::Zero(variables);
          end_row(w, side == 0, d, 1.0L, row);
          rows.push_back(row);
          values.push_back(*fixed[i][d]);
        }
      } else if (i > 0 && i < m && d <= k) {
        Vector row = Vector::Zero(variables);
        end_row(i - 1, true, d, 1.0L, row);
        end_row(i, false, d, -1.0L, row);
        rows.push_back(row);
        values.push_back(0.0L);
      }
    }
  qp.hessian = std::move(hessian);
  return qp;
}

Vector reference_row(const std::vector<double>& times, int n, int segment, double t, int derivative) {
  const int m = static_cast<int>(times.size()) - 1;
  Vector row = Vector::Zero(m * n);
  const long double T = times[segment + 1] - times[segment];
  const long double u = (t - times[segment]) / T;
  for (int i = 0; i < n; ++i) row[segment * n + i] = power_derivative(i, derivative, u, T);
  return row;
}

ReferenceSolution reference_min_snap(const std::vector<double>& times,
                                     const std::vector<planner::FixedValues>& fixed, int n, int k) {
  const int m = static_cast<int>(times.size()) - 1;
  const int variables = m * n;
  const ReferenceQp qp = reference_qp(times, fixed, n, k);
  const Matrix& hessian = qp.hessian;
  const std::vector<Vector>& rows = qp.rows;
  const std::vector<long double>& values = qp.values;
  const int constraints = static_cast<int>(rows.size());
  Matrix kkt = Matrix::Zero(variables + constraints, variables + constraints);
  Vector rhs = Vector::Zero(variables + constraints);
  kkt.topLeftCorner(variables, variables) = hessian;
  for (int r = 0; r < constraints; ++r) {
    kkt.block(variables + r, 0, 1, variables) = rows[r].transpose();
    kkt.block(0, variables + r, variables, 1) = rows[r];
    rhs[variables + r] = values[r];
  }
  const Vector solution = kkt.partialPivLu().solve(rhs);
  ReferenceSolution result;
  result.times = times;
  const Vector x = solution.head(variables);
  result.cost = 0.5L * x.dot(hessian * x);
  for (int w = 0; w < m; ++w) {
    std::vector<long double> a(n);
    for (int i = 0; i < n; ++i) a[i] = x[w * n + i];
    result.coefficients.push_back(a);
  }
  return result;
}

}  // namespace snapplan::testing
