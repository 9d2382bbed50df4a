#pragma once
// An independent second formulation of the keyframe problem, for tests only: the power
// basis in normalised local time u = (t − t_w)/T_w ∈ [0, 1], the exact cost Hessian of
// ∫(dᵏx/dtᵏ)² dt in that basis, and the dense KKT system solved by LU in long double.
// It shares no code with the planner but the problem's data types.
#include "snapplan/planner/model/problem.h"

#include <Eigen/Dense>

#include <vector>

namespace snapplan::testing {

struct ReferenceSolution {
  long double cost = 0.0L;
  // Per segment, power-basis coefficients in u: x = Σ_i a_i u^i.
  std::vector<std::vector<long double>> coefficients;
  std::vector<double> times;
  // dᵈx/dtᵈ at time t (right-continuous at knots, as the planner).
  long double evaluate(double t, int derivative) const;
};

// The QP of one axis in that basis: variables a (segment-major, n per segment), cost
// ½ aᵀ H a = ∫(dᵏx/dtᵏ)² dt, equalities rows · a = values (fixed values, continuity).
struct ReferenceQp {
  Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> hessian;
  std::vector<Eigen::Matrix<long double, Eigen::Dynamic, 1>> rows;
  std::vector<long double> values;
};
ReferenceQp reference_qp(const std::vector<double>& times, const std::vector<planner::FixedValues>& fixed,
                         int coefficients, int minimized_derivative);
// The row of dᵈx/dtᵈ at time t in those variables (t on segment `segment`).
Eigen::Matrix<long double, Eigen::Dynamic, 1> reference_row(const std::vector<double>& times,
                                                            int coefficients, int segment, double t,
                                                            int derivative);

// Same semantics as MinSnapProblem: fixed[i][j] set = value at keyframe i (both sides if
// interior); free orders 0..k are continuous at interior keyframes.
ReferenceSolution reference_min_snap(const std::vector<double>& times,
                                     const std::vector<planner::FixedValues>& fixed, int coefficients,
                                     int minimized_derivative);

}  // namespace snapplan::testing
