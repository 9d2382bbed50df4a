// The block Cholesky sweep (solvers/block_tridiagonal.h) against Eigen's dense Cholesky of the
// same matrix, for the block sizes compiled with fixed bounds and for others, and its refusal
// of matrices that are not positive definite.
#include "snapplan/solvers/block_tridiagonal.h"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <random>

namespace snapplan::solvers {
namespace {

// A random SPD block-tridiagonal matrix: W Wᵀ + I with W block lower bidiagonal, written into
// `matrix` and returned dense.
Eigen::MatrixXd random_chain(int blocks, int b, unsigned seed, BlockTridiagonal& matrix) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  const int n = blocks * b;
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < blocks; ++i)
    for (int r = 0; r < b; ++r)
      for (int c = 0; c < b; ++c) {
        w(i * b + r, i * b + c) = normal(rng);
        if (i > 0) w(i * b + r, (i - 1) * b + c) = normal(rng);
      }
  const Eigen::MatrixXd dense = w * w.transpose() + Eigen::MatrixXd::Identity(n, n);
  matrix.reset(blocks, b);
  for (int i = 0; i < blocks; ++i)
    for (int c = 0; c < b; ++c)
      for (int r = 0; r < b; ++r) {
        matrix.diagonal(i)[r + c * b] = dense(i * b + r, i * b + c);
        if (i + 1 < blocks) matrix.coupling(i)[r + c * b] = dense(i * b + r, (i + 1) * b + c);
      }
  return dense;
}

// Condition numbers of these matrices are below ~1e4, so double precision gives ~1e-12
// relative; 1e-10 leaves room and would still catch any wrong block or transposition.
TEST(BlockTridiagonalCholesky, SolvesLikeADenseCholeskyForEveryBlockSize) {
  for (int b : {1, 2, 3, 5, 7, 9})
    for (int blocks : {1, 2, 7}) {
      BlockTridiagonal matrix;
      const Eigen::MatrixXd dense = random_chain(blocks, b, 10u * b + blocks, matrix);
      const int n = blocks * b;
      Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(n, 3);
      const Eigen::MatrixXd expected = dense.llt().solve(rhs);
      Eigen::MatrixXd product(n, 3);
      matrix.multiply(expected.data(), product.data(), 3);
      EXPECT_LT((product - dense * expected).norm(), 1e-12 * (dense * expected).norm());
      BlockTridiagonalCholesky factor;
      ASSERT_TRUE(factor.factorize(matrix)) << "b " << b << " blocks " << blocks;
      factor.solve(rhs.data(), 3);
      EXPECT_LT((rhs - expected).lpNorm<Eigen::Infinity>(), 1e-10 * expected.lpNorm<Eigen::Infinity>())
          << "b " << b << " blocks " << blocks;
    }
}

// A zero diagonal entry in block 3 (semidefinite) and a negative one in block 1
// (indefinite): the factorisation stops at that block instead of returning numbers.
TEST(BlockTridiagonalCholesky, RefusesMatricesThatAreNotPositiveDefinite) {
  BlockTridiagonal matrix;
  random_chain(5, 3, 7u, matrix);
  BlockTridiagonal singular = matrix;
  for (int r = 0; r < 3; ++r) {
    singular.diagonal(3)[r + 2 * 3] = singular.diagonal(3)[2 + r * 3] = 0.0;
    singular.coupling(2)[r + 2 * 3] = singular.coupling(3)[2 + r * 3] = 0.0;
  }
  BlockTridiagonalCholesky factor;
  EXPECT_FALSE(factor.factorize(singular));
  EXPECT_EQ(factor.failed_block(), 3);
  BlockTridiagonal indefinite = matrix;
  indefinite.diagonal(1)[0] = -indefinite.diagonal(1)[0];
  EXPECT_FALSE(factor.factorize(indefinite));
  EXPECT_EQ(factor.failed_block(), 1);
  EXPECT_TRUE(factor.factorize(matrix));
}

}  // namespace
}  // namespace snapplan::solvers
