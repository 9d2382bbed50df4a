#pragma once
// x, y and z of a vehicle with inequalities as one QP: corridors and polytopes couple the
// axes. Variables [x̃; ỹ; z̃], each block as in MinSnapProblem; each sampled family (P) of
// inequality_constraints.h gives one row per sample, mapped to nondimensional units: a real
// derivative r_a⁽ᵈ⁾ is β₂ α⁻ᵈ r̃_a⁽ᵈ⁾ (+ β₁ for d = 0). The frame must share one position
// scale (NondimensionalFrame::share_position_scale) so that Σ_a ½ x̃_aᵀH x̃_a is the real
// cost times one factor.
#include "snapplan/planner/formulation/min_snap_problem.h"
#include "snapplan/planner/formulation/nondimensional.h"
#include "snapplan/planner/formulation/qp_backend.h"
#include "snapplan/planner/model/problem.h"
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/ipopt_qp.h"

#include <Eigen/Dense>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace snapplan::planner {

class JointPositionQp {
 public:
  JointPositionQp(const Vehicle& vehicle, size_t index, const Basis& basis, const NondimensionalFrame& frame);

  // Our dense dual active-set method up to kDenseVariableLimit variables (its O(n³) set-up
  // costs ~0.7 s at 1200), warm-started from `active_set_guess`; beyond, unless forced, the
  // sparse interior point of Ipopt.
  solvers::QpResult solve(QpBackend backend, const std::vector<int>& active_set_guess = {}) const;
  bool uses_ipopt(QpBackend backend) const;

  const solvers::SparseQp& qp() const { return qp_; }
  // The row of Σ_a w_a r_a⁽ᵈ⁾(t) ≤ bound at real time t on segment w, in the QP's variables:
  // its non-zero entries (column, value) and its right-hand side.
  struct Row {
    std::vector<std::pair<int, double>> entries;
    double bound = 0.0;
    Eigen::RowVectorXd dense(int variables) const;
  };
  Row point_row(int segment, double time, int derivative, const std::array<double, 3>& weights,
                double bound) const;
  // The position at real time t on segment w as a map of the QP's variables: axis a is
  // scale[a] · basis · x[first[a] .. first[a] + n) + shift[a]. A position needs only one
  // segment's coefficients, so this is n numbers where point_row's dense form has 3 n_w n.
  struct PositionRow {
    Eigen::RowVectorXd basis;
    std::array<int, 3> first{};
    std::array<double, 3> scale{}, shift{};
    Eigen::Vector3d at(const Eigen::Ref<const Eigen::VectorXd>& x) const;
    // Adds weight · direction · r(t)'s variable part to `row` at column offset `offset` and
    // returns the constant part weight · direction · shift.
    double add_to(Eigen::Ref<Eigen::RowVectorXd> row, int offset, const Eigen::Vector3d& direction,
                  double weight) const;
  };
  PositionRow position_row(int segment, double time) const;
  int block() const { return block_; }  // variables per axis
  const std::string& description(int inequality) const { return descriptions_[inequality]; }
  // Σ_a ½ x̃_aᵀ H x̃_a.
  double nondimensional_cost(const Eigen::VectorXd& primal) const;
  // ∂/∂T̃_w of the Lagrangian ½ xᵀHx + λᵀ(A x − b) + μᵀ(G x − h) at a primal-dual optimum:
  // by the envelope theorem, the derivative of the optimal cost in the segment durations
  // (one-sided where the active set changes). The sample rows sit at fixed fractions of
  // their segment, so by (B) entry i of a row of derivative d scales as T̃^{e_i − d}
  // (LegendreBasis::duration_power) and ∂G/∂T̃_w = (e_i − d)/T̃_w · G on segment w.
  Eigen::VectorXd duration_gradient(const solvers::QpResult& optimum) const;

 private:
  struct SampleRow {
    int segment, derivative;
  };
  std::shared_ptr<const LegendreBasis> legendre_;
  NondimensionalFrame frame_;
  std::vector<double> knots_;  // keyframe times, s
  std::vector<MinSnapProblem> axes_;
  std::vector<SampleRow> rows_;
  std::vector<std::string> descriptions_;
  solvers::SparseQp qp_;
  int block_ = 0;
};

}  // namespace snapplan::planner
