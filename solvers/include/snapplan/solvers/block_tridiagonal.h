#pragma once
// Symmetric positive definite block-tridiagonal systems, solved by a block Cholesky sweep.
//
//       [ D₀   B₀                ]
//   K = [ B₀ᵀ  D₁   B₁           ]      N diagonal blocks Dᵢ and N − 1 coupling blocks Bᵢ,
//       [      B₁ᵀ  D₂   ⋱       ]      all b × b (column-major)
//       [           ⋱    ⋱  Bₙ₋₂ ]
//       [              Bₙ₋₂ᵀ Dₙ₋₁]
//
// Factorisation K = 𝓛𝓛ᵀ with 𝓛 block lower bidiagonal (diagonal Lᵢ, sub-diagonal Yᵢᵀ):
//   L₀L₀ᵀ = D₀;   Yᵢ = Lᵢ₋₁⁻¹ Bᵢ₋₁,   LᵢLᵢᵀ = Dᵢ − YᵢᵀYᵢ          (i = 1..N−1)
// — the Riccati recursion of a chain: each Schur complement Dᵢ − YᵢᵀYᵢ is the cost-to-go of
// the blocks before i, and it stays positive definite when K is. The solve is one forward and
// one backward sweep, for any number of right-hand sides sharing the factor. Cost: about
// (7/3) b³ flops per block to factor and 4 b² per block and right-hand side to solve; memory
// 2 N b², sized once and reused while N and b do not grow. The kernels are compiled for the
// block sizes of min-snap chains (b = k + 1 = 2..7) with their loops unrolled, and for any
// other size with runtime bounds.
//
// No pivoting and no regularisation: a pivot that is not positive relative to its own entry of
// Dᵢ (below kPivotTolerance times it: cancellation by the Schur updates) stops the
// factorisation and names the block, so a caller can take another route for a singular or
// ill-conditioned system instead of receiving a wrong answer.
#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

namespace snapplan::solvers {

// f(std::integral_constant<int, B>{}) with B = b for the block sizes whose loops are worth
// unrolling (2..7: min-snap chains have b = k + 1), B = 0 (size known only at run time)
// otherwise: one dispatch for every kernel written over a block size.
template <typename F>
auto with_block_size(int b, F f) {
  switch (b) {
    case 2:
      return f(std::integral_constant<int, 2>{});
    case 3:
      return f(std::integral_constant<int, 3>{});
    case 4:
      return f(std::integral_constant<int, 4>{});
    case 5:
      return f(std::integral_constant<int, 5>{});
    case 6:
      return f(std::integral_constant<int, 6>{});
    case 7:
      return f(std::integral_constant<int, 7>{});
    default:
      return f(std::integral_constant<int, 0>{});
  }
}

// The matrix: N diagonal blocks and N − 1 couplings, b × b each, column-major.
class BlockTridiagonal {
 public:
  static constexpr int kMaxBlockSize = 64;
  // N blocks of size b ≤ kMaxBlockSize, every entry zero; keeps the storage of earlier calls.
  // Throws std::invalid_argument on other sizes.
  void reset(int blocks, int block_size);
  int blocks() const { return blocks_; }
  int block_size() const { return size_; }
  // Dᵢ and Bᵢ (i < N − 1); the caller fills both triangles of Dᵢ.
  double* diagonal(int i) { return &diagonal_[static_cast<size_t>(i) * size_ * size_]; }
  double* coupling(int i) { return &coupling_[static_cast<size_t>(i) * size_ * size_]; }
  const double* diagonal(int i) const { return &diagonal_[static_cast<size_t>(i) * size_ * size_]; }
  const double* coupling(int i) const { return &coupling_[static_cast<size_t>(i) * size_ * size_]; }
  // Y = K X for `columns` columns, column-major with leading dimension N·b.
  void multiply(const double* x, double* y, int columns = 1) const;
  // max |K_ij| over the stored blocks.
  double max_abs() const;

 private:
  int blocks_ = 0;
  int size_ = 0;
  std::vector<double> diagonal_;
  std::vector<double> coupling_;
};

class BlockTridiagonalCholesky {
 public:
  // A pivot below this fraction of its diagonal entry is treated as zero: the factor would
  // then have lost more than ~8 of its 16 digits.
  static constexpr double kPivotTolerance = 1e-8;

  // Factors K in the storage it is given: a copy of an lvalue (K stays as given, for
  // residuals), or, moved in, K itself (no copy). False when a pivot fails; failed_block()
  // then says which.
  bool factorize(BlockTridiagonal matrix);
  // The factor's storage, given up for the caller to fill with the next K (BlockTridiagonal::
  // reset keeps its capacity): a solver that factors in place allocates once.
  BlockTridiagonal release() { return std::move(factor_); }
  int failed_block() const { return failed_block_; }
  // Solves K X = F in place for `columns` right-hand sides, column-major with leading
  // dimension N·b. Only after a successful factorize().
  void solve(double* rhs, int columns) const;

 private:
  // Lᵢ in the diagonal blocks (with 1/ℓ_jj in place of each diagonal entry ℓ_jj, so that the
  // sweeps multiply), Yᵢ₊₁ in the couplings.
  BlockTridiagonal factor_;
  int failed_block_ = -1;
};

}  // namespace snapplan::solvers
