#include "snapplan/solvers/block_tridiagonal.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace snapplan::solvers {

namespace {

// The kernels, for a block size B known at compile time (B > 0) or given at run time (B = 0,
// then `runtime` is the size). Blocks are column-major: entry (r, c) at r + c·b.
template <int B>
struct Kernels {
  int b;
  explicit Kernels(int runtime) : b(B > 0 ? B : runtime) {}

  // L Lᵀ = A in place (lower triangle, with reciprocal diagonal); false when a pivot is not
  // above kPivotTolerance times its entry in `given` (the block's diagonal before any Schur
  // update), or is NaN. Relative to its own entry, the test does not change when K is scaled
  // symmetrically, as K is by the different derivative orders of a chain.
  bool factor(double* a, const double* given) const {
    for (int j = 0; j < b; ++j) {
      double pivot = a[j + j * b];
      for (int p = 0; p < j; ++p) pivot -= a[j + p * b] * a[j + p * b];
      if (!(pivot > BlockTridiagonalCholesky::kPivotTolerance * given[j])) return false;
      const double inverse = 1.0 / std::sqrt(pivot);
      a[j + j * b] = inverse;
      for (int r = j + 1; r < b; ++r) {
        double v = a[r + j * b];
        for (int p = 0; p < j; ++p) v -= a[r + p * b] * a[j + p * b];
        a[r + j * b] = v * inverse;
      }
    }
    return true;
  }
  // X ← L⁻¹ X for X of `columns` columns with leading dimension ld.
  void lower_solve(const double* l, double* x, int columns, int ld) const {
    for (int c = 0; c < columns; ++c) {
      double* v = x + static_cast<size_t>(c) * ld;
      for (int r = 0; r < b; ++r) {
        double s = v[r];
        for (int p = 0; p < r; ++p) s -= l[r + p * b] * v[p];
        v[r] = s * l[r + r * b];
      }
    }
  }
  // X ← L⁻ᵀ X.
  void upper_solve(const double* l, double* x, int columns, int ld) const {
    for (int c = 0; c < columns; ++c) {
      double* v = x + static_cast<size_t>(c) * ld;
      for (int r = b - 1; r >= 0; --r) {
        double s = v[r];
        for (int p = r + 1; p < b; ++p) s -= l[p + r * b] * v[p];
        v[r] = s * l[r + r * b];
      }
    }
  }
  // D ← D − Yᵀ Y (lower triangle).
  void schur_update(const double* y, double* d) const {
    for (int c = 0; c < b; ++c)
      for (int r = c; r < b; ++r) {
        double s = 0.0;
        for (int p = 0; p < b; ++p) s += y[p + r * b] * y[p + c * b];
        d[r + c * b] -= s;
      }
  }

  bool factorize(BlockTridiagonal& f, int& failed) const {
    double given[BlockTridiagonal::kMaxBlockSize];  // the diagonal of Dᵢ as given
    for (int i = 0; i < f.blocks(); ++i) {
      double* d = f.diagonal(i);
      for (int j = 0; j < b; ++j) given[j] = std::abs(d[j + j * b]);
      if (i > 0) {
        double* y = f.coupling(i - 1);
        lower_solve(f.diagonal(i - 1), y, b, b);  // Yᵢ = Lᵢ₋₁⁻¹ Bᵢ₋₁
        schur_update(y, d);
      }
      if (!factor(d, given)) {
        failed = i;
        return false;
      }
    }
    return true;
  }

  void solve(const BlockTridiagonal& f, double* rhs, int columns) const {
    const int n = f.blocks();
    const int ld = n * b;
    for (int i = 0; i < n; ++i) {
      double* x = rhs + static_cast<size_t>(i) * b;
      if (i > 0) {
        const double* y = f.coupling(i - 1);  // xᵢ −= Yᵢᵀ xᵢ₋₁
        for (int c = 0; c < columns; ++c) {
          const double* previous = x - b + static_cast<size_t>(c) * ld;
          double* v = x + static_cast<size_t>(c) * ld;
          for (int r = 0; r < b; ++r) {
            double s = 0.0;
            for (int p = 0; p < b; ++p) s += y[p + r * b] * previous[p];
            v[r] -= s;
          }
        }
      }
      lower_solve(f.diagonal(i), x, columns, ld);
    }
    for (int i = n - 1; i >= 0; --i) {
      double* x = rhs + static_cast<size_t>(i) * b;
      if (i + 1 < n) {
        const double* y = f.coupling(i);  // xᵢ −= Yᵢ₊₁ xᵢ₊₁
        for (int c = 0; c < columns; ++c) {
          const double* next = x + b + static_cast<size_t>(c) * ld;
          double* v = x + static_cast<size_t>(c) * ld;
          for (int p = 0; p < b; ++p)
            for (int r = 0; r < b; ++r) v[r] -= y[r + p * b] * next[p];
        }
      }
      upper_solve(f.diagonal(i), x, columns, ld);
    }
  }

  // Y = K X for `columns` columns of leading dimension N·b.
  void multiply(const BlockTridiagonal& k, const double* x, double* y, int columns) const {
    const int n = k.blocks();
    const size_t ld = static_cast<size_t>(n) * b;
    for (int column = 0; column < columns; ++column, x += ld, y += ld)
      for (int i = 0; i < n; ++i) {
        const double* xi = x + static_cast<size_t>(i) * b;
        double* yi = y + static_cast<size_t>(i) * b;
        const double* d = k.diagonal(i);
        for (int r = 0; r < b; ++r) yi[r] = 0.0;
        for (int c = 0; c < b; ++c)
          for (int r = 0; r < b; ++r) yi[r] += d[r + c * b] * xi[c];
        if (i > 0) {
          const double* before = k.coupling(i - 1);  // Bᵢ₋₁ᵀ xᵢ₋₁
          for (int r = 0; r < b; ++r)
            for (int c = 0; c < b; ++c) yi[r] += before[c + r * b] * xi[c - b];
        }
        if (i + 1 < n) {
          const double* after = k.coupling(i);  // Bᵢ xᵢ₊₁
          for (int c = 0; c < b; ++c)
            for (int r = 0; r < b; ++r) yi[r] += after[r + c * b] * xi[c + b];
        }
      }
  }
};

// f(Kernels<B>) for the block size b.
template <typename F>
auto with_kernels(int b, F f) {
  return with_block_size(b, [&](auto size) { return f(Kernels<decltype(size)::value>(b)); });
}

}  // namespace

void BlockTridiagonal::reset(int blocks, int block_size) {
  if (blocks < 0 || block_size < 1 || block_size > kMaxBlockSize)
    throw std::invalid_argument("BlockTridiagonal: need 1 <= block size <= 64 and blocks >= 0");
  blocks_ = blocks;
  size_ = block_size;
  const size_t area = static_cast<size_t>(block_size) * block_size;
  diagonal_.assign(area * blocks, 0.0);
  coupling_.assign(area * std::max(blocks - 1, 0), 0.0);
}

void BlockTridiagonal::multiply(const double* x, double* y, int columns) const {
  with_kernels(size_, [&](const auto& kernels) { kernels.multiply(*this, x, y, columns); });
}

double BlockTridiagonal::max_abs() const {
  auto largest = [](const std::vector<double>& v) {
    return v.empty() ? 0.0
                     : Eigen::Map<const Eigen::ArrayXd>(v.data(), static_cast<Eigen::Index>(v.size()))
                           .abs()
                           .maxCoeff();
  };
  return std::max(largest(diagonal_), largest(coupling_));
}

bool BlockTridiagonalCholesky::factorize(BlockTridiagonal matrix) {
  factor_ = std::move(matrix);
  failed_block_ = -1;
  return with_kernels(factor_.block_size(),
                      [&](const auto& kernels) { return kernels.factorize(factor_, failed_block_); });
}

void BlockTridiagonalCholesky::solve(double* rhs, int columns) const {
  with_kernels(factor_.block_size(), [&](const auto& kernels) { kernels.solve(factor_, rhs, columns); });
}

}  // namespace snapplan::solvers
