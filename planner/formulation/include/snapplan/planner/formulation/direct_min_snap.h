#pragma once
// The equality-constrained min-snap problem of the axes that share one fixed pattern, solved
// directly. When every column fixes one constant position and zero higher derivatives (a
// heading nobody gave, a hover), that constant is the answer: it meets every condition at
// zero cost, and the minimiser is unique (planner::validate) — no system is solved, which
// also spares the chain solver a long chain pinned only at its ends, whose boundary system
// loses positive definiteness in rounding (10⁵ free headings). Otherwise by the chain
// solver (min_snap_chain.h) where its reduction is exact and it accepts the system, and
// else — n < 2k + 2, an order above k fixed, or a boundary system it refuses as not
// numerically positive definite — by MinSnapProblem's sparse KKT solve
// (solvers/equality_qp.h, with regularisation and refinement). All give the same variables,
// so everything after (map back, cache, plan) does not depend on the route taken.
// Keeps both solvers' workspaces and analyses: re-plans of one structure pay the numbers only.
#include "snapplan/planner/formulation/min_snap_chain.h"
#include "snapplan/planner/formulation/min_snap_problem.h"
#include "snapplan/solvers/equality_qp.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace snapplan::planner {

class DirectMinSnapSolver {
 public:
  DirectMinSnapSolver();

  // One column per entry of `fixed` (fixed[c][i]: keyframe i's values, set where the pattern
  // is), at nondimensional durations T̃. Adds the time spent building a MinSnapProblem, when
  // one is needed, to *build_s. False with message() when the sparse solve fails too.
  bool solve(const std::shared_ptr<const LegendreBasis>& basis, const std::vector<double>& durations,
             const FixedPattern& pattern, const std::vector<const std::vector<FixedValues>*>& fixed,
             double* build_s = nullptr);

  // Of the last successful solve: (n·m) × columns coefficients in MinSnapProblem's order.
  const Eigen::MatrixXd& coefficients() const { return coefficients_; }
  const std::string& message() const { return message_; }
  bool used_chain() const { return used_chain_; }
  bool used_constant() const { return constant_; }
  int conditions() const { return conditions_; }              // equality conditions per column
  int refinement_steps() const { return refinement_steps_; }  // 0 on the chain
  // The route's residual: the chain's relative backward error, or the sparse solve's
  // ‖stationarity‖∞ and ‖feasibility‖∞ (absolute, nondimensional), the larger.
  double residual() const { return residual_; }
  // Column c's nondimensional cost ½ xᵀHx and its derivative in each T̃_w (envelope theorem:
  // from the boundary system, or from the sparse solve's multipliers).
  double cost(int column) const;
  Eigen::VectorXd duration_gradient(int column) const;

 private:
  bool solve_constant(const LegendreBasis& basis, const FixedPattern& pattern,
                      const std::vector<const std::vector<FixedValues>*>& fixed);

  MinSnapChain chain_;
  solvers::EqualityQpSolver sparse_;
  std::optional<MinSnapProblem> problem_;  // of the last sparse solve
  Eigen::MatrixXd multipliers_;            // of the last sparse solve
  Eigen::MatrixXd coefficients_;
  std::vector<double> durations_;
  std::shared_ptr<const LegendreBasis> basis_;
  std::string message_;
  bool used_chain_ = false;
  bool constant_ = false;
  int conditions_ = 0;
  int refinement_steps_ = 0;
  double residual_ = 0.0;
};

}  // namespace snapplan::planner
