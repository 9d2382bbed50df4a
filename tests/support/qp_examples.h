#pragma once
// A shared library of test QPs (in the manner of Drake's quadratic_program_examples): each
// says where it comes from and what its answer is, and every QP solver's test uses them.
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/sparse_qp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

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

// min ½‖x‖² subject to x₀ = 1 and x₀ = 2: the equalities themselves conflict.
inline solvers::DenseQp contradictory_equalities_qp() {
  solvers::DenseQp qp = contradictory_bounds_qp();
  qp.inequality_matrix.resize(0, 2);
  qp.inequality_values.resize(0);
  qp.equality_matrix.resize(2, 2);
  qp.equality_matrix << 1, 0, 1, 0;
  qp.equality_values.resize(2);
  qp.equality_values << 1, 2;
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

// Random strictly convex QP; when `zero_block`, the last variables have no cost and the
// equalities pin them (the structure of the Legendre basis).
inline solvers::DenseQp random_qp(int n, int equalities, int inequalities, int zero_block, std::mt19937& rng,
                                  double margin = 0.1) {
  solvers::DenseQp qp;
  const Eigen::MatrixXd root = random_matrix(n - zero_block, n - zero_block, rng);
  qp.hessian = Eigen::MatrixXd::Zero(n, n);
  qp.hessian.topLeftCorner(n - zero_block, n - zero_block) =
      root * root.transpose() + 0.1 * Eigen::MatrixXd::Identity(n - zero_block, n - zero_block);
  qp.linear_cost = random_matrix(n, 1, rng);
  qp.equality_matrix = random_matrix(equalities, n, rng);
  qp.equality_values = random_matrix(equalities, 1, rng);
  qp.inequality_matrix = random_matrix(inequalities, n, rng);
  // margin > 0 keeps x = 0 strictly inside the inequalities; margin < 0 may make them empty.
  qp.inequality_values = random_matrix(inequalities, 1, rng).array().abs() + margin;
  return qp;
}

// Independent reference: the optimum is the best feasible point among the minimisers over
// "equalities + every subset of the inequalities held as equalities" (the optimum is one
// of them; every other feasible one costs at least as much). Dense LU on each KKT system.
struct Enumerated {
  bool feasible = false;
  double objective = std::numeric_limits<double>::infinity();
  Eigen::VectorXd x;
};
inline Enumerated enumerate_active_sets(const solvers::DenseQp& qp) {
  const int n = qp.variables();
  const int me = static_cast<int>(qp.equality_matrix.rows());
  const int mi = static_cast<int>(qp.inequality_matrix.rows());
  Enumerated best;
  for (unsigned mask = 0; mask < (1u << mi); ++mask) {
    std::vector<int> rows;
    for (int i = 0; i < mi; ++i)
      if (mask >> i & 1u) rows.push_back(i);
    const int m = me + static_cast<int>(rows.size());
    if (m > n) continue;
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + m, n + m);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
    kkt.topLeftCorner(n, n) = qp.hessian;
    rhs.head(n) = -qp.linear_cost;
    for (int r = 0; r < m; ++r) {
      const Eigen::RowVectorXd row =
          r < me ? qp.equality_matrix.row(r) : qp.inequality_matrix.row(rows[r - me]);
      kkt.block(n + r, 0, 1, n) = row;
      kkt.block(0, n + r, n, 1) = row.transpose();
      rhs[n + r] = r < me ? qp.equality_values[r] : qp.inequality_values[rows[r - me]];
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(kkt);
    if (!lu.isInvertible()) continue;
    const Eigen::VectorXd x = lu.solve(rhs).head(n);
    if (mi > 0 && (qp.inequality_matrix * x - qp.inequality_values).maxCoeff() > 1e-9) continue;
    const double objective = 0.5 * x.dot(qp.hessian * x) + qp.linear_cost.dot(x);
    if (objective < best.objective) best = {true, objective, x};
  }
  return best;
}

// Optimality: stationarity and feasibility to 1e-9, recomputed here; complementarity at the
// solvers' own feasibility tolerance: a row with a positive multiplier holds as an equality
// to 1e-10 · (1 + |h_i|) per unit of its norm (DualActiveSetOptions::feasibility_tolerance).
inline void expect_kkt(const solvers::DenseQp& qp, const solvers::QpResult& result) {
  Eigen::VectorXd gradient = qp.hessian * result.primal + qp.linear_cost;
  if (qp.equality_matrix.rows() > 0) gradient += qp.equality_matrix.transpose() * result.equality_multipliers;
  if (qp.inequality_matrix.rows() > 0)
    gradient += qp.inequality_matrix.transpose() * result.inequality_multipliers;
  EXPECT_LT(gradient.lpNorm<Eigen::Infinity>(), 1e-9);
  if (qp.inequality_matrix.rows() == 0) return;
  EXPECT_GE(result.inequality_multipliers.minCoeff(), 0.0);
  const Eigen::VectorXd slack = qp.inequality_matrix * result.primal - qp.inequality_values;
  EXPECT_LT(slack.maxCoeff(), 1e-9);
  for (Eigen::Index i = 0; i < slack.size(); ++i) {
    if (result.inequality_multipliers[i] == 0.0) continue;
    EXPECT_LT(std::abs(slack[i]),
              1e-10 * (1.0 + std::abs(qp.inequality_values[i])) * qp.inequality_matrix.row(i).norm())
        << "row " << i;
  }
}

// Brute-force check of a solver (solve: DenseQp → QpResult) on 80 random QPs of 7 variables,
// 2 equalities and 9 inequalities (a third with zero-cost variables, a quarter possibly
// infeasible): the status, the optimum (1e-9 in the objective, 1e-8 in x) and the KKT
// conditions against enumerate_active_sets. The family must exercise optima with active
// constraints and infeasible problems.
template <typename Solve>
void expect_enumeration_matches(Solve solve) {
  std::mt19937 rng(1983);
  int solved = 0, infeasible = 0, active = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const int zero_block = trial % 3 == 0 ? 2 : 0;
    const solvers::DenseQp qp = random_qp(7, 2, 9, zero_block, rng, trial % 4 == 3 ? -2.0 : 0.1);
    const Enumerated reference = enumerate_active_sets(qp);
    const solvers::QpResult result = solve(qp);
    if (!reference.feasible) {
      EXPECT_EQ(result.status, solvers::QpStatus::kInfeasible) << "trial " << trial << ": " << result.brief();
      ++infeasible;
      continue;
    }
    ASSERT_TRUE(result.optimal()) << "trial " << trial << ": " << result.brief();
    EXPECT_NEAR(result.objective, reference.objective, 1e-9 * (1.0 + std::abs(reference.objective))) << trial;
    EXPECT_LT((result.primal - reference.x).lpNorm<Eigen::Infinity>(), 1e-8) << trial;
    expect_kkt(qp, result);
    ++solved;
    active += static_cast<int>(result.active_set.size());
  }
  std::printf("enumeration: %d optimal (%d active constraints in all), %d infeasible\n", solved, active,
              infeasible);
  EXPECT_GT(solved, 40);
  EXPECT_GT(active, solved);
  EXPECT_GT(infeasible, 0);
}

// A planted optimum: a Legendre-like diagonal Hessian whose last 3 variables have no cost,
// 3 equalities and 10 inequalities, of which rows `active` bind with multipliers in
// [0.5, 2] and the others are strictly inactive; the QP's optimum is (x, λ, μ).
struct PlantedOptimum {
  solvers::DenseQp qp;
  Eigen::VectorXd x, lambda, mu;
  std::vector<int> active = {1, 4, 6};
};
inline PlantedOptimum planted_optimum() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(0.5, 2.0);
  const int n = 12, me = 3, mi = 10;
  PlantedOptimum planted;
  solvers::DenseQp& qp = planted.qp;
  qp.hessian = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n - 3; ++i) qp.hessian(i, i) = uniform(rng) / (2 * i + 1);
  qp.equality_matrix = random_matrix(me, n, rng);
  qp.inequality_matrix = random_matrix(mi, n, rng);
  planted.x = random_matrix(n, 1, rng);
  planted.lambda = random_matrix(me, 1, rng);
  planted.mu = Eigen::VectorXd::Zero(mi);
  for (int i : planted.active) planted.mu[i] = uniform(rng);
  qp.equality_values = qp.equality_matrix * planted.x;
  qp.inequality_values = qp.inequality_matrix * planted.x;
  for (int i = 0; i < mi; ++i)
    if (planted.mu[i] == 0.0) qp.inequality_values[i] += uniform(rng);  // strictly inactive
  qp.linear_cost = -qp.hessian * planted.x - qp.equality_matrix.transpose() * planted.lambda -
                   qp.inequality_matrix.transpose() * planted.mu;
  return planted;
}

// A solve of planted_optimum(): its x, λ, μ to 1e-9 and exactly its active rows.
inline void expect_planted(const PlantedOptimum& planted, const solvers::QpResult& result) {
  ASSERT_TRUE(result.optimal()) << result.brief();
  EXPECT_LT((result.primal - planted.x).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT((result.inequality_multipliers - planted.mu).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT((result.equality_multipliers - planted.lambda).lpNorm<Eigen::Infinity>(), 1e-9);
  std::vector<int> active = result.active_set;
  std::sort(active.begin(), active.end());
  EXPECT_EQ(active, planted.active);
  expect_kkt(planted.qp, result);
}

// The same QP with sparse matrices (what SparseDualActiveSetQp and Ipopt take).
inline solvers::SparseQp sparse_form(const solvers::DenseQp& qp) {
  solvers::SparseQp sparse;
  sparse.hessian = qp.hessian.sparseView();
  sparse.linear_cost = qp.linear_cost;
  sparse.equality_matrix = qp.equality_matrix.sparseView();
  sparse.equality_values = qp.equality_values;
  sparse.inequality_matrix = qp.inequality_matrix.sparseView();
  sparse.inequality_values = qp.inequality_values;
  return sparse;
}

}  // namespace snapplan::testing
