#pragma once
// An independent formulation of a one-segment obstacle problem, for tests only: x, y, z in
// the power basis of reference_min_snap.h, the time-step overlap rows (7.6) between
// consecutive steps, and for every interior step and obstacle the disjunction "outside one
// face of the inflated obstacle". (The keyframes' own disjunctions hold for any plan: their
// positions are fixed.) Its cost ½ xᵀHx is the plan's position cost.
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

}  // namespace snapplan::testing
