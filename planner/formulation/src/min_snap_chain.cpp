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

// T^{1−2k+j}, j = 0..2k: the powers every entry of Q_w carries (see segment_matrix).
void cost_powers(double duration, int k, double* power) {
  power[0] = integer_power(duration, 1 - 2 * k);
  for (int j = 1; j <= 2 * k; ++j) power[j] = power[j - 1] * duration;
}

// Segment w's Q_w (2b × 2b, column-major with leading dimension ld ≥ 2b) from the unit table
// Q₁: Q_w(α, β) = Q₁(α, β) T^{1−2k+d_α+d_β}, d the derivative order of each entry (its index
// mod b). B: b when unrolled, else 0.
template <int B>
void segment_matrix(const double* unit, int runtime_b, double duration, double* q, int ld) {
  const int b = B > 0 ? B : runtime_b;
  double power[2 * solvers::BlockTridiagonal::kMaxBlockSize];
  cost_powers(duration, b - 1, power);
  for (int c = 0; c < 2 * b; ++c)
    for (int r = 0; r < 2 * b; ++r) q[r + c * ld] = unit[r + c * 2 * b] * power[r % b + c % b];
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

void MinSnapChain::layout(const FixedPattern& pattern,
                          const std::vector<const std::vector<FixedValues>*>& fixed) {
  const int b = tables_.minimized_derivative + 1;
  const int knots = static_cast<int>(pattern.size());
  const int columns = static_cast<int>(fixed.size());
  conditions_ = condition_count(pattern, b - 1);
  int f = 1;
  for (int i = 0; i < knots; ++i) {
    int free = 0;
    for (int order = 0; order < b; ++order) free += !(pattern[i] >> order & 1u);
    f = std::max(f, free);
  }
  free_orders_.assign(static_cast<size_t>(knots) * f, -1);
  solution_.resize(static_cast<Eigen::Index>(knots) * b, columns);  // every entry written: here or expand()
  for (int i = 0; i < knots; ++i) {
    int slot = 0;
    for (int order = 0; order < b; ++order)
      if (!(pattern[i] >> order & 1u))
        free_orders_[static_cast<size_t>(i) * f + slot++] = order;
      else
        for (int c = 0; c < columns; ++c) solution_(i * b + order, c) = *(*fixed[c])[i][order];
  }
  reduced_rhs_.setZero(static_cast<Eigen::Index>(knots) * f, columns);
}

// Segment w's share of the reduced system, from its Q_w alone: the blocks on the free entries
// of knots w and w + 1, and −Q_w(free, known) z_known on the right-hand side (F = −K(:, known)
// z_known summed over segments).
template <int B>
void MinSnapChain::add_segment(int w, double duration, const FixedPattern& pattern,
                               solvers::BlockTridiagonal& reduced) {
  const int b = B > 0 ? B : tables_.minimized_derivative + 1;
  const int f = reduced.block_size();
  // Q_w with a zero row and column 2b, where the padded slots (−1) point: no branch per entry.
  const int ld = 2 * b + 1;
  double q[(2 * kLargestBlock + 1) * (2 * kLargestBlock + 1)];
  segment_matrix<B>(tables_.cost.data(), b, duration, q, ld);
  for (int e = 0; e <= 2 * b; ++e) q[2 * b + e * ld] = q[e + 2 * b * ld] = 0.0;
  int own[kLargestBlock], next[kLargestBlock];  // each slot's entry of ζ_w = (z_w, z_w+1)
  for (int s = 0; s < f; ++s) {
    const int a = free_orders_[static_cast<size_t>(w) * f + s],
              c = free_orders_[static_cast<size_t>(w + 1) * f + s];
    own[s] = a >= 0 ? a : 2 * b;
    next[s] = c >= 0 ? b + c : 2 * b;
  }
  double* left = reduced.diagonal(w);
  double* right = reduced.diagonal(w + 1);
  double* coupling = reduced.coupling(w);
  for (int t = 0; t < f; ++t)
    for (int s = 0; s < f; ++s) {
      left[s + t * f] += q[own[s] + own[t] * ld];
      right[s + t * f] += q[next[s] + next[t] * ld];
      coupling[s + t * f] = q[own[s] + next[t] * ld];
    }
  for (int e = 0; e < 2 * b; ++e) {  // the known entries of ζ_w
    const int knot = w + e / b;
    if (!(pattern[knot] >> (e % b) & 1u)) continue;
    for (Eigen::Index c = 0; c < solution_.cols(); ++c) {
      const double value = solution_(knot * b + e % b, c);
      double* rhs = reduced_rhs_.col(c).data() + static_cast<size_t>(w) * f;
      for (int s = 0; s < f; ++s) {
        rhs[s] -= q[own[s] + e * ld] * value;
        rhs[f + s] -= q[next[s] + e * ld] * value;
      }
    }
  }
}

void MinSnapChain::assemble(const std::vector<double>& durations, const FixedPattern& pattern,
                            solvers::BlockTridiagonal& reduced) {
  const int b = tables_.minimized_derivative + 1;
  const int knots = static_cast<int>(pattern.size());
  const int f = static_cast<int>(free_orders_.size()) / knots;
  reduced.reset(knots, f);
  solvers::with_block_size(b, [&](auto size) {
    for (int w = 0; w + 1 < knots; ++w) add_segment<decltype(size)::value>(w, durations[w], pattern, reduced);
  });
  for (int i = 0; i < knots; ++i)
    for (int s = 0; s < f; ++s)
      if (free_orders_[static_cast<size_t>(i) * f + s] < 0) reduced.diagonal(i)[s + s * f] = 1.0;
}

void MinSnapChain::expand() {
  const int b = tables_.minimized_derivative + 1;
  const int knots = static_cast<int>(solution_.rows()) / b;
  const int f = static_cast<int>(free_orders_.size()) / knots;
  for (int i = 0; i < knots; ++i)
    for (int s = 0; s < f; ++s)
      if (const int order = free_orders_[static_cast<size_t>(i) * f + s]; order >= 0)
        solution_.row(i * b + order) = reduced_rhs_.row(i * f + s);
}

// The free entries of the cost's gradient at z, (Σ_w Q_w ζ_w)(free) = K(free, :) z = K_ff z_f
// − F: the reduced system's residual, from each segment's Q_w again (the reduced matrix was
// factored in place), knot by knot as both of its segments have added to it.
template <int B>
double MinSnapChain::scaled_residual(const std::vector<double>& durations, double matrix_norm,
                                     const std::vector<double>& rhs_norms) const {
  const int b = B > 0 ? B : tables_.minimized_derivative + 1;
  const int ld = 2 * b;
  const int knots = static_cast<int>(durations.size()) + 1;
  const int f = static_cast<int>(free_orders_.size()) / knots;
  const Eigen::Index columns = solution_.cols();
  const double* unit = tables_.cost.data();
  // Per column: knot w's gradient, then knot w + 1's (2b), and the largest free entry so far.
  std::vector<double> gradient(static_cast<size_t>(columns) * ld, 0.0), residual(columns, 0.0);
  for (int w = 0; w < knots; ++w) {
    // Q_w ζ = T^{1−2k} diag(Tᵈ) Q₁ diag(Tᵈ) ζ: the unit table times scaled ζ, no Q_w built.
    double power[kLargestBlock];
    if (w + 1 < knots) {
      power[0] = 1.0;
      for (int d = 1; d < b; ++d) power[d] = power[d - 1] * durations[w];
    }
    const double front = w + 1 < knots ? integer_power(durations[w], 3 - 2 * b) : 0.0;  // T^{1−2k}, k = b − 1
    for (Eigen::Index c = 0; c < columns; ++c) {
      double* g = &gradient[static_cast<size_t>(c) * ld];
      if (w + 1 < knots) {
        const double* z = solution_.col(c).data() + static_cast<size_t>(w) * b;
        double y[2 * kLargestBlock] = {};
        for (int e = 0; e < 2 * b; ++e) {
          const double scaled = z[e] * power[e % b];
          for (int r = 0; r < 2 * b; ++r) y[r] += unit[r + e * ld] * scaled;
        }
        for (int r = 0; r < 2 * b; ++r) g[r] += front * power[r % b] * y[r];
      }
      for (int s = 0; s < f; ++s)
        if (const int order = free_orders_[static_cast<size_t>(w) * f + s]; order >= 0)
          residual[c] = std::max(residual[c], std::abs(g[order]));
      for (int r = 0; r < b; ++r) g[r] = g[b + r], g[b + r] = 0.0;
    }
  }
  double worst = 0.0;
  for (Eigen::Index c = 0; c < columns; ++c) {
    const double scale = matrix_norm * reduced_rhs_.col(c).lpNorm<Eigen::Infinity>() + rhs_norms[c];
    worst = std::max(worst, scale > 0.0 ? residual[c] / scale : residual[c]);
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
  layout(pattern, fixed);
  // The factor's storage from the last solve holds the new system: no allocation on re-plans.
  solvers::BlockTridiagonal reduced = factor_.release();
  assemble(durations, pattern, reduced);
  const double matrix_norm = 3.0 * reduced.block_size() * reduced.max_abs();  // ‖K‖∞ ≤ 3f max|K_ij|
  rhs_norms_.resize(reduced_rhs_.cols());
  for (Eigen::Index c = 0; c < reduced_rhs_.cols(); ++c)
    rhs_norms_[c] = reduced_rhs_.col(c).lpNorm<Eigen::Infinity>();
  if (!factor_.factorize(std::move(reduced))) {
    message_ = "the boundary-derivative system is not numerically positive definite at keyframe " +
               std::to_string(factor_.failed_block());
    return false;
  }
  factor_.solve(reduced_rhs_.data(), static_cast<int>(reduced_rhs_.cols()));  // now z's free entries
  expand();
  const int b = tables_.minimized_derivative + 1;
  residual_ = solvers::with_block_size(b, [&](auto size) {
    return scaled_residual<decltype(size)::value>(durations, matrix_norm, rhs_norms_);
  });
  if (!(residual_ <= kAcceptableResidual)) {
    message_ = "the boundary-derivative system's scaled residual " + std::to_string(residual_) +
               " is over tolerance";
    return false;
  }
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
    segment_matrix<0>(tables_.cost.data(), b, durations_[w], q.data(), 2 * b);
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
