#include "snapplan/planner/polynomial/bernstein.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <queue>
#include <stdexcept>
#include <utility>
#include <vector>

namespace snapplan::planner {

namespace {

// Row n of Pascal's triangle as doubles, C(n, 0..n), for the degrees products reach
// (2 × 31 + …): a pointer, so inner loops index it directly.
const double* binomial_row(int n) {
  static const std::vector<std::vector<double>> table = [] {
    std::vector<std::vector<double>> t(129);
    for (int i = 0; i < 129; ++i) {
      t[i].assign(i + 1, 1.0);
      for (int j = 1; j < i; ++j) t[i][j] = t[i - 1][j - 1] + t[i - 1][j];
    }
    return t;
  }();
  if (n < 0 || n >= static_cast<int>(table.size())) throw std::invalid_argument("Bernstein degree above 128");
  return table[n].data();
}

double binomial(int n, int k) { return k < 0 || k > n ? 0.0 : binomial_row(n)[k]; }

// Coefficients on [0, u] and [u, 1] (de Casteljau at u).
void split(const Eigen::VectorXd& b, Eigen::VectorXd& left, Eigen::VectorXd& right, double u = 0.5) {
  const int n = static_cast<int>(b.size()) - 1;
  Eigen::VectorXd work = b;
  left.resize(n + 1);
  right.resize(n + 1);
  left[0] = work[0];
  right[n] = work[n];
  for (int level = 1; level <= n; ++level) {
    for (int k = 0; k <= n - level; ++k) work[k] = (1.0 - u) * work[k] + u * work[k + 1];
    left[level] = work[0];
    right[n - level] = work[n - level];
  }
}

constexpr int kLargestInterpolationDegree = 31;
constexpr int kLargestProductFactor = 64;  // binomial_row reaches 128 = 2 × 64

// Column p: the degree-(n−1) Bernstein coefficients of L_p(2u − 1), which in degree p are
// (−1)^{p+j} C(p, j), raised by degree elevation. One table per n, built when first asked
// for (all 32 at once cost a short-lived process about 2 ms).
Eigen::MatrixXd build_legendre_to_bernstein(int size) {
  const int degree = size - 1;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(size, size);
  for (int p = 0; p < size; ++p)
    for (int k = 0; k <= degree; ++k) {
      for (int j = std::max(0, k - (degree - p)); j <= std::min(p, k); ++j)
        m(k, p) += ((p + j) % 2 ? -1.0 : 1.0) * binomial(p, j) * binomial(p, j) * binomial(degree - p, k - j);
      m(k, p) /= binomial(degree, k);
    }
  return m;
}

const Eigen::MatrixXd& legendre_to_bernstein(int n) {
  constexpr int kLargest = 32;  // LegendreBasis allows n ≤ 32
  if (n < 1 || n > kLargest) throw std::invalid_argument("Legendre series longer than 32 coefficients");
  static std::array<std::once_flag, kLargest + 1> built;
  static std::array<Eigen::MatrixXd, kLargest + 1> tables;
  std::call_once(built[n], [n] { tables[n] = build_legendre_to_bernstein(n); });
  return tables[n];
}

}  // namespace

BernsteinPolynomial::BernsteinPolynomial(Eigen::VectorXd coefficients)
    : coefficients_(std::move(coefficients)) {
  if (coefficients_.size() == 0) throw std::invalid_argument("a Bernstein polynomial needs a coefficient");
}

BernsteinPolynomial BernsteinPolynomial::from_segment(const PiecewisePolynomial& polynomial, int segment,
                                                      int derivative) {
  const Eigen::VectorXd legendre = polynomial.legendre_series(segment, derivative);
  Eigen::VectorXd coefficients(legendre.size());
  bernstein_from_legendre(legendre.data(), static_cast<int>(legendre.size()), coefficients.data());
  return BernsteinPolynomial(std::move(coefficients));
}

void bernstein_from_legendre(const double* legendre, int n, double* out) {
  Eigen::Map<Eigen::VectorXd>(out, n).noalias() =
      legendre_to_bernstein(n) * Eigen::Map<const Eigen::VectorXd>(legendre, n);
}

double BernsteinPolynomial::operator()(double u) const {
  Eigen::VectorXd work = coefficients_;
  for (int level = 1; level <= degree(); ++level)
    for (int k = 0; k <= degree() - level; ++k) work[k] = (1.0 - u) * work[k] + u * work[k + 1];
  return work[0];
}

BernsteinPolynomial BernsteinPolynomial::elevated(int target) const {
  const int m = degree();
  if (target == m) return *this;
  if (target < m) throw std::invalid_argument("degree elevation cannot lower the degree");
  Eigen::VectorXd b = Eigen::VectorXd::Zero(target + 1);
  for (int k = 0; k <= target; ++k) {
    for (int j = std::max(0, k - (target - m)); j <= std::min(m, k); ++j)
      b[k] += binomial(m, j) * binomial(target - m, k - j) * coefficients_[j];
    b[k] /= binomial(target, k);
  }
  return BernsteinPolynomial(std::move(b));
}

BernsteinPolynomial BernsteinPolynomial::restricted(double u0, double u1) const {
  if (!(0.0 <= u0 && u0 < u1 && u1 <= 1.0)) throw std::invalid_argument("restricted needs 0 <= u0 < u1 <= 1");
  Eigen::VectorXd left, right, unused;
  split(coefficients_, left, unused, u1);  // [0, u1]
  split(left, unused, right, u0 / u1);     // [u0, u1]
  return BernsteinPolynomial(std::move(right));
}

const std::vector<double>& interpolation_nodes(int degree) {
  static const std::vector<std::vector<double>> nodes = [] {
    std::vector<std::vector<double>> all(kLargestInterpolationDegree + 1);
    all[0] = {0.5};
    for (int n = 1; n <= kLargestInterpolationDegree; ++n)
      for (int j = 0; j <= n; ++j) all[n].push_back(0.5 * (1.0 - std::cos(M_PI * j / n)));
    return all;
  }();
  if (degree < 0 || degree > kLargestInterpolationDegree)
    throw std::invalid_argument("interpolation degree above 31");
  return nodes[degree];
}

const Eigen::MatrixXd& values_to_bernstein(int degree) {
  static const std::vector<Eigen::MatrixXd> maps = [] {
    std::vector<Eigen::MatrixXd> all(kLargestInterpolationDegree + 1);
    for (int n = 0; n <= kLargestInterpolationDegree; ++n) {
      const std::vector<double>& s = interpolation_nodes(n);
      Eigen::MatrixXd vandermonde(n + 1, n + 1);
      for (int j = 0; j <= n; ++j)
        for (int k = 0; k <= n; ++k)
          vandermonde(j, k) = binomial(n, k) * std::pow(s[j], k) * std::pow(1.0 - s[j], n - k);
      all[n] = vandermonde.fullPivLu().inverse();
    }
    return all;
  }();
  if (degree < 0 || degree > kLargestInterpolationDegree)
    throw std::invalid_argument("interpolation degree above 31");
  return maps[degree];
}

BernsteinPolynomial BernsteinPolynomial::operator+(const BernsteinPolynomial& other) const {
  const int degree = std::max(this->degree(), other.degree());
  return BernsteinPolynomial(elevated(degree).coefficients_ + other.elevated(degree).coefficients_);
}

BernsteinPolynomial BernsteinPolynomial::operator*(const BernsteinPolynomial& other) const {
  const int m = degree(), n = other.degree();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m + n + 1);
  const double *cm = binomial_row(m), *cn = binomial_row(n), *cmn = binomial_row(m + n);
  for (int i = 0; i <= m; ++i) {
    const double left = cm[i] * coefficients_[i];
    for (int j = 0; j <= n; ++j) b[i + j] += left * cn[j] * other.coefficients_[j];
  }
  for (int k = 0; k <= m + n; ++k) b[k] /= cmn[k];
  return BernsteinPolynomial(std::move(b));
}

void sum_of_squares(const double* f0, const double* f1, const double* f2, int degree, double* out) {
  const double *c = binomial_row(degree), *c2 = binomial_row(2 * degree);
  double g[3][kLargestProductFactor + 1];
  const double* f[] = {f0, f1, f2};
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i <= degree; ++i) g[a][i] = c[i] * f[a][i];
  for (int k = 0; k <= 2 * degree; ++k) out[k] = 0.0;
  for (int i = 0; i <= degree; ++i) {  // each product g_i g_j with i ≠ j twice, once
    out[2 * i] += g[0][i] * g[0][i] + g[1][i] * g[1][i] + g[2][i] * g[2][i];
    for (int j = i + 1; j <= degree; ++j)
      out[i + j] += 2.0 * (g[0][i] * g[0][j] + g[1][i] * g[1][j] + g[2][i] * g[2][j]);
  }
  for (int k = 0; k <= 2 * degree; ++k) out[k] /= c2[k];
}

BernsteinPolynomial BernsteinPolynomial::operator*(double scale) const {
  return BernsteinPolynomial(coefficients_ * scale);
}

namespace {

// Σ c_k B_k^{size−1}(s) by de Casteljau, in `work` (size numbers).
double de_casteljau(const double* c, int size, double s, double* work) {
  std::copy_n(c, size, work);
  for (int level = 1; level < size; ++level)
    for (int k = 0; k < size - level; ++k) work[k] = (1.0 - s) * work[k] + s * work[k + 1];
  return work[0];
}

struct ConcavePeak {
  double s, value, slope;  // local position, f there, |f'| there
};

// The maximum of a node's f (coefficients c on its sub-interval, local s ∈ [0, 1]) when f is
// concave there — every second difference of c negative, so f'' < 0 by the hull property of
// f'' = N(N−1) Σ Δ²c_k B_k^{N−2}. Then f' decreases: the maximum is at an end where f' keeps
// its sign, else at the one root of f', found by Newton's method kept inside the bracket
// where f' changes sign (bisection when a step leaves it). Concavity gives
// f(s') ≤ f(s) + f'(s)(s' − s) ≤ f(s) + |f'(s)| on the node: the node is settled with that
// bound, no subdivision. A smooth interior maximum becomes concave after a few halvings,
// where subdivision alone would halve some fifteen times more to reach 1e-9.
std::optional<ConcavePeak> concave_peak(const double* c, int size, double tolerance, double* work) {
  const int n = size - 1;
  if (n < 2) return std::nullopt;
  for (int k = 0; k + 2 <= n; ++k)
    if (c[k + 2] - 2.0 * c[k + 1] + c[k] >= 0.0) return std::nullopt;
  if (c[1] <= c[0]) return ConcavePeak{0.0, c[0], 0.0};
  if (c[n] >= c[n - 1]) return ConcavePeak{1.0, c[n], 0.0};
  double slope[32], curvature[32];  // f' and f'' in Bernstein form, degrees n − 1 and n − 2
  for (int k = 0; k < n; ++k) slope[k] = n * (c[k + 1] - c[k]);
  for (int k = 0; k + 1 < n; ++k) curvature[k] = (n - 1) * (slope[k + 1] - slope[k]);
  // Newton until |f'(s)| — the node's bound above f(s) — is a quarter of the tolerance.
  double low = 0.0, high = 1.0, s = 0.5, d = de_casteljau(slope, n, s, work);
  for (int iteration = 0; iteration < 60 && std::abs(d) > 0.25 * tolerance; ++iteration) {
    (d > 0.0 ? low : high) = s;
    double next = s - d / de_casteljau(curvature, n - 1, s, work);  // f'' < 0
    if (!(next > low && next < high)) next = 0.5 * (low + high);
    if (next == s) break;
    s = next;
    d = de_casteljau(slope, n, s, work);
  }
  return ConcavePeak{s, de_casteljau(c, size, s, work), std::abs(d)};
}

}  // namespace

CertifiedExtremum certified_maximum(const BernsteinPolynomial& f, double tolerance, double known,
                                    int max_nodes) {
  // Nodes' coefficients live in one pool of slots of N + 1 numbers: a split writes its right
  // half over its node's slot and its left half into a new one, so no node allocates.
  struct Node {
    double upper, u0, u1;
    int slot;
    bool settled = false;  // its bound came from concave_peak: a second visit subdivides it
    bool operator<(const Node& other) const { return upper < other.upper; }
  };
  const Eigen::VectorXd& b = f.coefficients();
  const int size = static_cast<int>(b.size());
  std::vector<double> pool(b.data(), b.data() + size);
  auto take_slot = [&]() {
    pool.resize(pool.size() + size);
    return static_cast<int>(pool.size() / size) - 1;
  };
  CertifiedExtremum best;
  best.value = b[0];
  best.u = 0.0;
  if (b[size - 1] > best.value) {
    best.value = b[size - 1];
    best.u = 1.0;
  }
  std::vector<Node> open{{b.maxCoeff(), 0.0, 1.0, 0}};  // a max-heap on the bounds
  std::vector<double> work(size);
  for (int nodes = 0; !open.empty() && nodes < max_nodes; ++nodes) {
    if (open.front().upper - std::max(best.value, known) <= tolerance) break;
    std::pop_heap(open.begin(), open.end());
    const Node node = open.back();
    open.pop_back();
    if (size <= 32 && !node.settled) {
      if (const std::optional<ConcavePeak> peak = concave_peak(
              pool.data() + static_cast<size_t>(node.slot) * size, size, tolerance, work.data())) {
        if (peak->value > best.value) {
          best.value = peak->value;
          best.u = node.u0 + peak->s * (node.u1 - node.u0);
        }
        open.push_back({peak->value + peak->slope, node.u0, node.u1, node.slot, true});
        std::push_heap(open.begin(), open.end());
        continue;
      }
    }
    // de Casteljau at ½: the left half into a new slot, the right half over the node's own.
    const int left = take_slot();
    double* l = pool.data() + static_cast<size_t>(left) * size;
    double* r = pool.data() + static_cast<size_t>(node.slot) * size;
    std::copy_n(r, size, work.data());
    l[0] = work[0];
    for (int level = 1; level < size; ++level) {
      for (int k = 0; k < size - level; ++k) work[k] = 0.5 * (work[k] + work[k + 1]);
      l[level] = work[0];
      r[size - 1 - level] = work[size - 1 - level];
    }
    const double middle = 0.5 * (node.u0 + node.u1);
    if (r[0] > best.value) {  // the value at the middle
      best.value = r[0];
      best.u = middle;
    }
    open.push_back({*std::max_element(l, l + size), node.u0, middle, left});
    std::push_heap(open.begin(), open.end());
    open.push_back({*std::max_element(r, r + size), middle, node.u1, node.slot});
    std::push_heap(open.begin(), open.end());
  }
  best.bound = open.empty() ? best.value : std::max(best.value, open.front().upper);
  return best;
}

CertifiedExtremum certified_minimum(const BernsteinPolynomial& f, double tolerance, double known,
                                    int max_nodes) {
  CertifiedExtremum negated = certified_maximum(f * -1.0, tolerance, -known, max_nodes);
  negated.value = -negated.value;
  negated.bound = -negated.bound;
  return negated;
}

}  // namespace snapplan::planner
