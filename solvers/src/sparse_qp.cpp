#include "snapplan/solvers/sparse_qp.h"

#include <cmath>

namespace snapplan::solvers {

std::string SparseQp::invalid_reason() const {
  const auto n = hessian.rows();
  if (hessian.cols() != n || linear_cost.size() != n) return "hessian or linear_cost has the wrong size";
  if (equality_matrix.cols() != n || equality_values.size() != equality_matrix.rows())
    return "equality_matrix or equality_values has the wrong size";
  if (inequality_matrix.cols() != n || inequality_values.size() != inequality_matrix.rows())
    return "inequality_matrix or inequality_values has the wrong size";
  for (const SparseMatrix* m : {&hessian, &equality_matrix, &inequality_matrix})
    for (int i = 0; i < m->nonZeros(); ++i)
      if (!std::isfinite(m->valuePtr()[i])) return "non-finite numbers in the problem";
  if (!linear_cost.allFinite() || !equality_values.allFinite() || !inequality_values.allFinite())
    return "non-finite numbers in the problem";
  return "";
}

DenseQp SparseQp::dense() const {
  return {Eigen::MatrixXd(hessian),           linear_cost,
          Eigen::MatrixXd(equality_matrix),   equality_values,
          Eigen::MatrixXd(inequality_matrix), inequality_values};
}

}  // namespace snapplan::solvers
