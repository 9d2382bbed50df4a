#include "snapplan/planner/formulation/min_snap_chain.h"

#include <algorithm>
#include <cmath>

namespace snapplan::planner {

namespace {

// The highest order bit set anywhere in the pattern, or −1.
int highest_fixed_order(const FixedPattern& pattern) {
  int highest = -1;
  for (unsigned bits : pattern)
    for (int order = 0; order <= kMaxFixedOrder; ++order)
      if (bits >> order & 1u) highest = std::max(highest, order);
  return highest;
}

// T^{1−2k+j}, j = 0..2k: the powers every entry of Q_w carries (see add_segment).
void cost_powers(double duration, int k, double* power) {
  power[0] = integer_power(duration, 1 - 2 * k);
  for (int j = 1; j <= 2 * k; ++j) power[j] = power[j - 1] * duration;
}

// Segment w's part of the boundary system from the unit table Q₁ (2b × 2b, column-major):
// Q_w(α, β) = Q₁(α, β) T^{1−2k+d_α+d_β}, and within each b × b quadrant d_α + d_β = r + c,
// so the three quadrants share one table of powers. B: b when unrolled, else 0.
template <int B>
void add_segment(const double* unit, int runtime_b, double duration, double* left, double* right,
                 double* coupling) {
  const int b = B > 0 ? B : runtime_b;
  const int k = b - 1;
  double power[2 * solvers::BlockTridiagonal::kMaxBlockSize];
  cost_powers(duration, k, power);
  const int ld = 2 * b;
  for (int c = 0; c < b; ++c)
    for (int r = 0; r < b; ++r) {
      const double p = power[r + c];
      left[r + c * b] += unit[r + c * ld] * p;
      right[r + c * b] += unit[(b + r) + (b + c) * ld] * p;
      coupling[r + c * b] = unit[r + (b + c) * ld] * p;
    }
}

}  // namespace

int MinSnapChain::condition_count(const FixedPattern& pattern, int minimized_derivative) {
  const int knots = static_cast<int>(pattern.size());
  int conditions = 0;
  for (int i = 0; i < knots; ++i) {
    const bool interior = i > 0 && i + 1 < knots;
    for (int order = 0; order <= minimized_derivative; ++order)
      conditions += pattern[i] >> order & 1u ? (interior ? 2 : 1) : (interior ? 1 : 0);
  }
  return conditions;
}

bool MinSnapChain::applies(const LegendreBasis& basis, const FixedPattern& pattern) {
  const int k = basis.minimized_derivative();
  return basis.coefficients() >= 2 * k + 2 && highest_fixed_order(pattern) <= k && pattern.size() >= 2;
}

void MinSnapChain::prepare_tables(const LegendreBasis& basis) {
  const int n = basis.coefficients();
  const int k = basis.minimized_derivative();
  if (tables_.coefficients == n && tables_.minimized_derivative == k) return;
  const int legendre = n - k;
  const int b = k + 1;
  // M₁ (rows: start order k, end orders 0..k; columns: the Legendre functions) and the Taylor
  // part's end values E (orders 0..k of sʲ at s = 1), at T = 1.
  Eigen::MatrixXd m(k + 2, legendre);
  Eigen::MatrixXd taylor_end(b, k);
  double values[32];
  basis.evaluate_at_boundary(false, 1.0, k, values);
  for (int p = 0; p < legendre; ++p) m(0, p) = values[p];
  for (int d = 0; d <= k; ++d) {
    basis.evaluate_at_boundary(true, 1.0, d, values);
    for (int p = 0; p < legendre; ++p) m(1 + d, p) = values[p];
    for (int j = 0; j < k; ++j) taylor_end(d, j) = values[legendre + j];
  }
  tables_.factorial_inverse.assign(k, 1.0);
  for (int j = 1; j < k; ++j) tables_.factorial_inverse[j] = tables_.factorial_inverse[j - 1] / j;
  // R₁: ζ̂ ↦ r, what the Legendre part must supply once the Taylor part (c_{n−k+j} = ẑ_j/j!)
  // is in place: the start order k (the Taylor part has none) and the end orders 0..k.
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(k + 2, 2 * b);
  r(0, k) = 1.0;
  for (int d = 0; d <= k; ++d) {
    r(1 + d, b + d) = 1.0;
    for (int j = 0; j < k; ++j) r(1 + d, j) -= taylor_end(d, j) * tables_.factorial_inverse[j];
  }
  Eigen::VectorXd inverse_weights(legendre);  // D₁⁻¹
  for (int p = 0; p < legendre; ++p) inverse_weights[p] = 2.0 * p + 1.0;
  const Eigen::MatrixXd gram = m * inverse_weights.asDiagonal() * m.transpose();  // G₁
  const Eigen::LDLT<Eigen::MatrixXd> gram_factor(gram);
  const Eigen::MatrixXd multiplier = gram_factor.solve(r);  // G₁⁻¹ R₁
  tables_.cost = r.transpose() * multiplier;
  tables_.cost = 0.5 * (tables_.cost + tables_.cost.transpose()).eval();
  tables_.legendre_rows = (inverse_weights.asDiagonal() * m.transpose() * multiplier).transpose();
  tables_.coefficients = n;
  tables_.minimized_derivative = k;
}

void MinSnapChain::segment_cost(double duration, Eigen::MatrixXd& q) const {
  const int k = tables_.minimized_derivative;
  const int b = k + 1;
  // Q_w(α, β) = Q₁(α, β) T^{1−2k+d_α+d_β}: the powers T^{1−2k+j}, j = 0..2k.
  double power[32];  // 2k + 1 ≤ 31 (k ≤ 15: n ≤ 32)
  cost_powers(duration, k, power);
  for (int c = 0; c < 2 * b; ++c) {
    const int dc = c < b ? c : c - b;
    for (int r = 0; r < 2 * b; ++r) q(r, c) = tables_.cost(r, c) * power[(r < b ? r : r - b) + dc];
  }
}

void MinSnapChain::assemble(const std::vector<double>& durations) {
  const int b = tables_.minimized_derivative + 1;
  const int segments = static_cast<int>(durations.size());
  system_.reset(segments + 1, b);
  solvers::with_block_size(b, [&](auto size) {
    for (int w = 0; w < segments; ++w)
      add_segment<decltype(size)::value>(tables_.cost.data(), b, durations[w], system_.diagonal(w),
                                         system_.diagonal(w + 1), system_.coupling(w));
  });
}

// Moves the known entries of z to the right-hand side, F = −K(:, known) z_known, and keeps
// the system of the free entries only: knot i's free orders in its first slots of a block of
// f = the most free entries of any knot, the slots left over (at knots with fewer) identity
// rows with zero right-hand side. The known values go into z at once.
void MinSnapChain::reduce(const FixedPattern& pattern,
                          const std::vector<const std::vector<FixedValues>*>& fixed) {
  const int b = system_.block_size();
  const int knots = system_.blocks();
  const int columns = static_cast<int>(fixed.size());
  int f = 1;
  conditions_ = condition_count(pattern, b - 1);
  for (int i = 0; i < knots; ++i) {
    int free = 0;
    for (int order = 0; order < b; ++order) free += !(pattern[i] >> order & 1u);
    f = std::max(f, free);
  }
  free_orders_.assign(static_cast<size_t>(knots) * f, -1);
  solution_.setZero(static_cast<Eigen::Index>(knots) * b, columns);
  product_.setZero(static_cast<Eigen::Index>(knots) * b, columns);  // F over every entry
  for (int i = 0; i < knots; ++i) {
    int slot = 0;
    for (int order = 0; order < b; ++order) {
      if (!(pattern[i] >> order & 1u)) {
        free_orders_[static_cast<size_t>(i) * f + slot++] = order;
        continue;
      }
      const double* diagonal = system_.diagonal(i);
      const double* before = i > 0 ? system_.coupling(i - 1) : nullptr;  // rows of knot i − 1: column `order`
      const double* after = i + 1 < knots ? system_.coupling(i) : nullptr;  // rows of knot i + 1: row `order`
      for (int c = 0; c < columns; ++c) {
        const double value = *(*fixed[c])[i][order];
        solution_(i * b + order, c) = value;
        for (int r = 0; r < b; ++r) {
          product_(i * b + r, c) -= diagonal[r + order * b] * value;
          if (before) product_((i - 1) * b + r, c) -= before[r + order * b] * value;
          if (after) product_((i + 1) * b + r, c) -= after[order + r * b] * value;
        }
      }
    }
  }
  reduced_.reset(knots, f);
  reduced_rhs_.setZero(static_cast<Eigen::Index>(knots) * f, columns);
  for (int i = 0; i < knots; ++i) {
    const int* own = &free_orders_[static_cast<size_t>(i) * f];
    const int* next = i + 1 < knots ? own + f : nullptr;
    double* diagonal = reduced_.diagonal(i);
    for (int s = 0; s < f; ++s) {
      if (own[s] < 0) {
        diagonal[s + s * f] = 1.0;
        continue;
      }
      for (int c = 0; c < columns; ++c) reduced_rhs_(i * f + s, c) = product_(i * b + own[s], c);
      for (int t = 0; t < f; ++t)
        if (own[t] >= 0) diagonal[s + t * f] = system_.diagonal(i)[own[s] + own[t] * b];
      if (next)
        for (int t = 0; t < f; ++t)
          if (next[t] >= 0) reduced_.coupling(i)[s + t * f] = system_.coupling(i)[own[s] + next[t] * b];
    }
  }
}

void MinSnapChain::expand() {
  const int b = system_.block_size();
  const int f = reduced_.block_size();
  for (int i = 0; i < reduced_.blocks(); ++i)
    for (int s = 0; s < f; ++s)
      if (const int order = free_orders_[static_cast<size_t>(i) * f + s]; order >= 0)
        solution_.row(i * b + order) = reduced_solution_.row(i * f + s);
}

double MinSnapChain::scaled_residual() {
  product_.resize(reduced_rhs_.rows(), reduced_rhs_.cols());
  const double matrix_norm = 3.0 * reduced_.block_size() * reduced_.max_abs();  // ‖K‖∞ ≤ 3f max|K_ij|
  reduced_.multiply(reduced_solution_.data(), product_.data(), static_cast<int>(reduced_solution_.cols()));
  double worst = 0.0;
  for (Eigen::Index c = 0; c < reduced_rhs_.cols(); ++c) {
    const double residual = (product_.col(c) - reduced_rhs_.col(c)).lpNorm<Eigen::Infinity>();
    const double scale = matrix_norm * reduced_solution_.col(c).lpNorm<Eigen::Infinity>() +
                         reduced_rhs_.col(c).lpNorm<Eigen::Infinity>();
    worst = std::max(worst, scale > 0.0 ? residual / scale : residual);
  }
  return worst;
}

template <int B>
void MinSnapChain::recover_segment(const UnitTables& tables, int runtime_b, double duration, double scale,
                                   const double* z, double* out) {
  const int b = B > 0 ? B : runtime_b;
  const int k = b - 1;
  const int legendre = tables.coefficients - k;
  // a = T^{−k} K₁ ζ̂ with ζ̂ = diag(Tᵈ) ζ, as a sum of K₁'s columns.
  double scaled[2 * solvers::BlockTridiagonal::kMaxBlockSize];
  double power = scale;
  for (int d = 0; d < b; ++d, power *= duration) {
    scaled[d] = z[d] * power;
    scaled[b + d] = z[b + d] * power;
  }
  // Coefficient p is row p of K₁ (contiguous in K₁ᵀ, 2b long: unrolled when b is known) times ζ̂.
  const double* row = tables.legendre_rows.data();
  for (int p = 0; p < legendre; ++p, row += 2 * b) {
    double sum = 0.0;
    for (int e = 0; e < 2 * b; ++e) sum += row[e] * scaled[e];
    out[p] = sum;
  }
  for (int j = 0; j < k; ++j) out[legendre + j] = z[j] * tables.factorial_inverse[j];
}

void MinSnapChain::recover(const std::vector<double>& durations, Eigen::MatrixXd& coefficients) const {
  const int n = tables_.coefficients;
  const int b = tables_.minimized_derivative + 1;
  const int segments = static_cast<int>(durations.size());
  coefficients.resize(static_cast<Eigen::Index>(segments) * n, solution_.cols());
  solvers::with_block_size(b, [&](auto size) {
    for (int w = 0; w < segments; ++w) {
      const double scale = integer_power(durations[w], 1 - b);  // T^{−k}
      for (Eigen::Index c = 0; c < solution_.cols(); ++c)
        recover_segment<decltype(size)::value>(tables_, b, durations[w], scale,
                                               solution_.col(c).data() + static_cast<size_t>(w) * b,
                                               coefficients.col(c).data() + static_cast<size_t>(w) * n);
    }
  });
}

bool MinSnapChain::solve(const LegendreBasis& basis, const std::vector<double>& durations,
                         const FixedPattern& pattern,
                         const std::vector<const std::vector<FixedValues>*>& fixed,
                         Eigen::MatrixXd& coefficients) {
  if (!applies(basis, pattern) || pattern.size() != durations.size() + 1) {
    message_ = "the chain reduction does not apply to this basis and pattern";
    return false;
  }
  prepare_tables(basis);
  assemble(durations);
  reduce(pattern, fixed);
  if (!factor_.factorize(reduced_)) {
    message_ = "the boundary-derivative system is not numerically positive definite at keyframe " +
               std::to_string(factor_.failed_block());
    return false;
  }
  reduced_solution_ = reduced_rhs_;
  factor_.solve(reduced_solution_.data(), static_cast<int>(reduced_solution_.cols()));
  residual_ = scaled_residual();
  if (!(residual_ <= kAcceptableResidual)) {
    message_ = "the boundary-derivative system's scaled residual " + std::to_string(residual_) +
               " is over tolerance";
    return false;
  }
  expand();
  durations_ = durations;
  recover(durations, coefficients);
  message_.clear();
  return true;
}

Eigen::VectorXd MinSnapChain::duration_gradient(int column) const {
  const int k = tables_.minimized_derivative;
  const int b = k + 1;
  const int segments = static_cast<int>(durations_.size());
  Eigen::VectorXd gradient(segments);
  Eigen::MatrixXd q(2 * b, 2 * b);
  for (int w = 0; w < segments; ++w) {
    segment_cost(durations_[w], q);
    const double* z = solution_.col(column).data() + static_cast<size_t>(w) * b;
    // Q_w(α, β) ∝ T^{1−2k+d_α+d_β}: its derivative is that exponent over T times itself.
    double sum = 0.0;
    for (int c = 0; c < 2 * b; ++c)
      for (int r = 0; r < 2 * b; ++r) sum += z[r] * q(r, c) * z[c] * (1 - 2 * k + r % b + c % b);
    gradient[w] = sum / durations_[w];
  }
  return gradient;
}

}  // namespace snapplan::planner
