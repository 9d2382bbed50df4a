#pragma once
// The equality-constrained minimum-snap QP of one axis, thesis (6.3)/(7.1) in the Legendre
// basis (7.2.2), in nondimensional time and space (§6.2.1, (6.4)).
//
// Variables: the n_p coefficients (B) of every segment, segment-major:
//   index(w, i) = w · n_p + i.
// Cost:  Σ_w ∫ (dᵏw̃/dτᵏ)² dτ = Σ_w Σ_p c_{w,p}² T̃_w/(2p+1)   (diagonal; ½xᵀHx with H = 2·diag)
// Constraints, for keyframe i = 0..m and derivative order j:
//   fixed (i, j) = v      at an end keyframe:     one row, the adjacent segment's end = v;
//                         at an interior keyframe: two rows, left end = v and right start = v;
//   free (i, j), j ≤ k    at an interior keyframe: continuity, left end − right start = 0.
// A fixed order at an interior keyframe implies its continuity, so no row is repeated.
//
// The matrices depend only on the durations and on *which* orders are fixed (the pattern),
// so axes that share a pattern share one factorisation, with one right-hand side each.
#include "snapplan/planner/model/problem.h"
#include "snapplan/planner/polynomial/legendre_basis.h"
#include "snapplan/solvers/equality_qp.h"

#include <memory>
#include <vector>

namespace snapplan::planner {

// Bit j of pattern[i] is set when order j is fixed at keyframe i.
using FixedPattern = std::vector<unsigned>;
FixedPattern fixed_pattern(const std::vector<Keyframe>& keyframes, int axis);
// x, y and z grouped by fixed pattern, in axis order: the axes of one group share one KKT
// matrix, so one factorisation serves them all (several right-hand sides).
std::vector<std::vector<int>> position_axes_by_pattern(const std::vector<Keyframe>& keyframes);

class MinSnapProblem {
 public:
  // durations: T̃_w of the m segments (positive). pattern: m+1 entries.
  MinSnapProblem(std::shared_ptr<const LegendreBasis> basis, std::vector<double> durations,
                 FixedPattern pattern);

  const LegendreBasis& basis() const { return *basis_; }
  int segment_count() const { return static_cast<int>(durations_.size()); }
  const std::vector<double>& durations() const { return durations_; }
  int variable_count() const { return segment_count() * basis_->coefficients(); }
  int constraint_count() const { return static_cast<int>(rows_.size()); }

  const solvers::SparseMatrix& hessian() const { return hessian_; }
  const solvers::SparseMatrix& constraint_matrix() const { return constraints_; }
  // b for one axis, from its fixed values per keyframe (fixed[i][j], set where the pattern is).
  Eigen::VectorXd constraint_values(const std::vector<FixedValues>& fixed) const;

  // ∂/∂T̃_w of the Lagrangian ½xᵀHx + λᵀ(Ax − b) at a primal-dual optimum (x, λ) with
  // H x + Aᵀλ = 0: by the envelope theorem, the derivative of the optimal cost with respect
  // to each segment's (nondimensional) duration. b does not depend on the durations.
  Eigen::VectorXd duration_gradient(const Eigen::VectorXd& solution,
                                    const Eigen::VectorXd& multipliers) const;

 private:
  struct Row {
    int keyframe;
    int order;
    bool fixed;              // b = fixed value; otherwise continuity, b = 0
    int left_segment = -1;   // the row holds + (segment's end value), when ≥ 0
    int right_segment = -1;  // and ± (segment's start value), when ≥ 0
    double right_sign = 1.0;
  };
  std::shared_ptr<const LegendreBasis> basis_;
  std::vector<double> durations_;
  FixedPattern pattern_;
  std::vector<Row> rows_;
  solvers::SparseMatrix hessian_;
  solvers::SparseMatrix constraints_;
};

}  // namespace snapplan::planner
