#pragma once
// A QP in sparse form: what the joint position problem is built as (ipopt_qp.h solves it
// directly; the active set takes its dense() form).
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/equality_qp.h"

#include <string>

namespace snapplan::solvers {

// The QP of dual_active_set_qp.h with sparse matrices: what large problems (hundreds of
// segments) are built as, since their dense form would not fit (n² entries).
struct SparseQp {
  SparseMatrix hessian;          // n × n, both triangles
  Eigen::VectorXd linear_cost;   // n
  SparseMatrix equality_matrix;  // m_e × n
  Eigen::VectorXd equality_values;
  SparseMatrix inequality_matrix;  // m_i × n
  Eigen::VectorXd inequality_values;

  int variables() const { return static_cast<int>(hessian.rows()); }
  std::string invalid_reason() const;
  DenseQp dense() const;
};

}  // namespace snapplan::solvers
