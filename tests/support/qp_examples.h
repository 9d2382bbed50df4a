#pragma once
// A shared library of test QPs (in the manner of Drake's quadratic_program_examples): each
// says where it comes from and what its answer is, and every QP solver's test uses them.
#include "snapplan/solvers/dual_active_set_qp.h"

#include <random>

namespace snapplan::testing {

inline Eigen::MatrixXd random_matrix(int rows, int cols, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

// min ½‖x‖² subject to x₀ ≤ −1 and −x₀ ≤ −1 (x₀ ≥ 1): infeasible, and no single
// inequality is at fault alone.
inline solvers::DenseQp contradictory_bounds_qp() {
  solvers::DenseQp qp;
  qp.hessian = Eigen::MatrixXd::Identity(2, 2);
  qp.linear_cost = Eigen::VectorXd::Zero(2);
  qp.equality_matrix.resize(0, 2);
  qp.equality_values.resize(0);
  qp.inequality_matrix.resize(2, 2);
  qp.inequality_matrix << 1, 0, -1, 0;
  qp.inequality_values.resize(2);
  qp.inequality_values << -1, -1;
  return qp;
}

// A random strictly convex QP made feasible by construction: a random point meets the
// equalities and, with a margin drawn from |N(0, 0.5²)|, the inequalities. With
// zero_block > 0 the last variables carry no cost and only the equalities pin them (the
// structure of the Legendre basis); the cost is scaled so that many inequalities bind.
inline solvers::DenseQp random_feasible_qp(int n, int equalities, int inequalities, int zero_block,
                                           std::mt19937& rng) {
  solvers::DenseQp qp;
  const Eigen::MatrixXd root = random_matrix(n - zero_block, n - zero_block, rng);
  qp.hessian = Eigen::MatrixXd::Zero(n, n);
  qp.hessian.topLeftCorner(n - zero_block, n - zero_block) =
      root * root.transpose() + 0.1 * Eigen::MatrixXd::Identity(n - zero_block, n - zero_block);
  qp.linear_cost = 10.0 * random_matrix(n, 1, rng);
  const Eigen::VectorXd feasible = random_matrix(n, 1, rng);
  qp.equality_matrix = random_matrix(equalities, n, rng);
  qp.equality_values = qp.equality_matrix * feasible;
  qp.inequality_matrix = random_matrix(inequalities, n, rng);
  qp.inequality_values = qp.inequality_matrix * feasible +
                         Eigen::VectorXd(random_matrix(inequalities, 1, rng).array().abs() * 0.5);
  return qp;
}

}  // namespace snapplan::testing
