#pragma once
// An independent formulation of a one-segment obstacle problem, for tests only: every
// vehicle's x, y, z in the power basis of reference_min_snap.h (all vehicles on the same
// keyframe times), the time-step overlap rows (7.6) between consecutive steps when there are
// obstacles, and the disjunctions "outside one face of the inflated obstacle" per vehicle and
// "one side of the separation rule (7.8)" per pair of vehicles (when team.joint) — at every
// interior step (collision.per_interval false; refinement times are not modelled), or per
// interval between consecutive steps, keyframes included, holding at both ends and the
// refinement times between, or (collision.guarantee continuous) at the interval's Bernstein
// control points, from a Taylor expansion in the power basis (obstacles of constant velocity
// only). Points the equalities fix are found by the row space of the equality rows and
// decided without a row. Its cost ½ xᵀHx is Σ_q μ_q J_q.
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"
#include "snapplan/solvers/branch_and_bound.h"

namespace snapplan::testing {

struct ReferenceMiqp {
  solvers::DenseQp qp;
  std::vector<solvers::Disjunction> disjunctions;
};
ReferenceMiqp reference_obstacle_miqp(const planner::Problem& problem);

// The minimum over every assignment of one alternative per disjunction, each solved as a
// convex QP on its own; +∞ when none is feasible.
double enumerate_assignments(const ReferenceMiqp& miqp);

// The planner's plan of a problem (no feasibility report) at the given steps
// (obstacle_refinement_rounds 0) beside the enumerated optimum of its reference MIQP, and the
// plan with the default refinement where the restriction binds (refined: never costlier).
struct PlanAndReference {
  planner::Plan plan;
  double reference = 0.0;
  planner::Plan refined;
};
PlanAndReference plan_against_reference(const planner::Problem& problem);

}  // namespace snapplan::testing
