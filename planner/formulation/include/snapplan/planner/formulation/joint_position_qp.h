#pragma once
// x, y and z of a vehicle with inequalities as one QP: corridors and polytopes couple the
// axes. Variables [x̃; ỹ; z̃], each block as in MinSnapProblem; each sampled family (P) of
// inequality_constraints.h gives one row per sample, mapped to nondimensional units: a real
// derivative r_a⁽ᵈ⁾ is β₂ α⁻ᵈ r̃_a⁽ᵈ⁾ (+ β₁ for d = 0). The frame must share one position
// scale (NondimensionalFrame::share_position_scale) so that Σ_a ½ x̃_aᵀH x̃_a is the real
// cost times one factor.
#include "snapplan/planner/formulation/inequality_constraints.h"
#include "snapplan/planner/formulation/min_snap_problem.h"
#include "snapplan/planner/formulation/nondimensional.h"
#include "snapplan/planner/formulation/qp_backend.h"
#include "snapplan/planner/model/problem.h"
#include "snapplan/solvers/dual_active_set_qp.h"
#include "snapplan/solvers/ipopt_qp.h"

#include <Eigen/Dense>

#include <array>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace snapplan::planner {

// Where the continuous families (Guarantee::kContinuous) of a vehicle are split: for family f
// of point_constraints(), its breakpoints 0 = u_0 < u_1 < … < u_m = 1 as fractions of its
// segment. A family beyond the list, or with an empty list, is one interval (the segment).
using ConstraintIntervals = std::vector<std::vector<double>>;
// Which families of point_constraints() give rows (empty: all). A family left out keeps its
// intervals; solve_refined leaves most motion-limit families out until the plan needs them.
using EnabledFamilies = std::vector<char>;

class JointPositionQp {
 public:
  // A continuous family gives, per sub-interval [u_i, u_{i+1}], one row per Bernstein
  // control point of its constrained quantity Σ_a w_a r_a⁽ᵈ⁾ there (degree n − 1 − d): the
  // quantity lies in their hull, so the rows hold it below its bound at every instant of
  // the sub-interval. A sampled family gives one row per sample time.
  JointPositionQp(const Vehicle& vehicle, size_t index, const Basis& basis, const NondimensionalFrame& frame,
                  const ConstraintIntervals& intervals = {}, const EnabledFamilies& enabled = {});

  // Our sparse dual active-set method (solvers/sparse_dual_active_set_qp.h) at every size,
  // warm-started from `active_set_guess`; Ipopt's interior point only when forced.
  solvers::QpResult solve(QpBackend backend, const std::vector<int>& active_set_guess = {}) const;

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
  // The control points of Σ_a w_a r_a⁽ᵈ⁾ − bound on the sub-interval [u0, u1] of segment w
  // (fractions of it) as rows ≤ 0: the values at the nodes of interpolation_nodes() mapped by
  // values_to_bernstein() (bernstein.h). Each is a combination of point rows at fixed
  // fractions of the segment, so duration_gradient's scaling law holds for them too.
  std::vector<Row> control_point_rows(int segment, double u0, double u1, int derivative,
                                      const std::array<double, 3>& weights, double bound) const;
  // The rows of one continuous family on one sub-interval: [first, first + count).
  struct IntervalRows {
    int family = 0, segment = 0;
    double u0 = 0.0, u1 = 1.0;
    int first = 0, count = 0;
  };
  const std::vector<IntervalRows>& interval_rows() const { return interval_rows_; }
  const ConstraintIntervals& intervals() const { return intervals_; }  // as built
  // Splits, at its middle, every sub-interval where the control-point hull rather than the
  // constraint limits the plan at `primal`: an interior control point k binds (within 1e-9
  // of the bound, relative) while the quantity at its Greville point k/N is more than
  // `tolerance` (the constraint's SI units) below the bound. Control points approach the
  // curve there as O(h²) in the interval's length h, so splitting converges. True when some
  // interval was split.
  bool refine(const Eigen::VectorXd& primal, double tolerance, ConstraintIntervals& intervals) const;
  // The rows of `active` (indices in `earlier`, a QP of the same vehicle, frame and families)
  // that this QP has too, as its indices: an active-set guess after refinement.
  // A row of an interval that was split is carried to the control point of a half at the
  // same Greville abscissa (both halves at the middle): where the bound was active it
  // most likely stays active.
  std::vector<int> carried_rows(const JointPositionQp& earlier, const std::vector<int>& active) const;
  // The inequality rows this vehicle's QP would have with `intervals`.
  int rows_with(const ConstraintIntervals& intervals) const;
  // Splits every sub-interval (the restriction was infeasible: it may be too tight anywhere).
  void split_all(ConstraintIntervals& intervals) const;
  // The largest control point of Σ w r⁽ᵈ⁾ − bound over the continuous rows at `primal`: a
  // bound on the excess of those constraints anywhere (≤ 0: they hold everywhere); nullopt
  // without continuous families.
  std::optional<double> certified_excess(const Eigen::VectorXd& primal) const;
  // The families of `families` (point_constraints() of this QP's vehicle) that this QP left
  // out, evaluated at its `primal` on the rows they would have — control points on their
  // intervals, or sample values — from the trajectory's values at the nodes, without building
  // the rows: those exceeding their bound by more than 1e-9 relatively (what the QP must take
  // in), and the largest excess of the continuous ones (−∞ without).
  struct LeftOutCheck {
    std::vector<int> violated;
    double continuous_excess = -std::numeric_limits<double>::infinity();
  };
  LeftOutCheck check_left_out(const std::vector<PointConstraint>& families, const EnabledFamilies& enabled,
                              const Eigen::VectorXd& primal) const;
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
  // The Bernstein control points of the position on [t0, t1] ⊂ segment w (real times), in
  // order: the position there lies in their convex hull, so a half-space holding all of
  // them holds the whole path of that interval (the continuous guarantee of obstacles and
  // pairs, collision_avoidance.h). Each is a PositionRow: the values at the nodes of
  // interpolation_nodes() mapped by values_to_bernstein() (bernstein.h), degree n − 1.
  std::vector<PositionRow> control_point_positions(int segment, double t0, double t1) const;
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
  int interval_degree(int family) const;  // control points per interval − 1 (0: none)
  struct SampleRow {
    int segment, derivative;
  };
  std::shared_ptr<const LegendreBasis> legendre_;
  NondimensionalFrame frame_;
  std::vector<double> knots_;  // keyframe times, s
  std::vector<MinSnapProblem> axes_;
  std::vector<SampleRow> rows_;
  std::vector<std::string> descriptions_;
  std::vector<IntervalRows> interval_rows_;
  // Per row: its family, the sub-interval [u0, u1] (a sample: its number as u0, u1 = −1) and
  // its control point: what carried_rows matches.
  std::vector<std::tuple<int, double, double, int>> row_keys_;
  ConstraintIntervals intervals_;  // as built, one list per family (continuous ones filled)
  solvers::SparseQp qp_;
  int block_ = 0;
};

// How far the continuous families are refined (PlanOptions carries the caller's choice).
struct RefinementOptions {
  double tolerance = 1e-4;  // SI units of each constraint (m, m/s, …): see JointPositionQp::refine
  int rounds = 8;           // at most this many re-solves
  // The work is bounded before each re-solve: a refinement that would give the QP more
  // inequality rows than this is not made (the plan keeps the coarser, still sound, rows).
  int max_rows = 20000;
  // Polled before each re-solve (and by SegmentCostFunction before each evaluation): true
  // stops with the last solve — a deadline or a cancel (PlanOptions::interrupted), after
  // which the planner abandons the plan.
  std::function<bool()> interrupted = nullptr;
};

// A vehicle's joint QP solved, then solved again with its continuous families' sub-intervals
// split where the hull binds loosely (JointPositionQp::refine) until none does or the rounds
// run out; a restriction found infeasible is split everywhere and tried again (the hull, not
// the constraints, may be what conflicts). Always from one interval per family, so the
// result is a function of the problem alone (segment-time optimisation differentiates it).
//
// Motion limits (motion_limits.h) give hundreds of families per segment, few of which bind:
// they are taken in lazily. The first QP has none of them; after each solve, the families
// whose rows the result breaks are added and the QP solved again (a relaxation whose optimum
// keeps every left-out row is the optimum with all of them), before any refinement round.
// The returned QP holds the families taken in; the others were checked to hold at its result,
// on the same control points (`all_families_excess`).
struct RefinedSolve {
  JointPositionQp qp;  // the last QP solved
  solvers::QpResult result;
  int rounds = 0;
  long iterations = 0;       // over every solve
  double build_s = 0.0;      // constructing the QPs
  bool row_limited = false;  // refinement stopped at RefinementOptions::max_rows
  int lazy_passes = 0;       // solves that took in motion-limit families
  // certified_excess over every family, the ones left out too (nullopt without continuous
  // families, or when the last solve failed).
  std::optional<double> all_families_excess;
};
RefinedSolve solve_refined(const Vehicle& vehicle, size_t index, const Basis& basis,
                           const NondimensionalFrame& frame, QpBackend backend,
                           const RefinementOptions& options, const std::vector<int>& active_set_guess = {});

}  // namespace snapplan::planner
