#pragma once
// The FCL clearance check of a planned trajectory (ClearanceReport in plan.h): the real
// vehicle shape, not inflated, along the whole trajectory against every obstacle, moving
// ones at their positions at each time (geometry/clearance.h does the FCL queries).
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"

namespace snapplan::planner {

ClearanceReport check_clearance(const Problem& problem, const Vehicle& vehicle, const VehiclePlan& plan);

// The certificates (ClearanceReport::certified, PairSeparation::certified_slack) bound the
// plan on the pieces between its collision steps from their control points, and halve a piece
// that certifies less than it should, up to this many times: the collision search splits its
// intervals at their middles (twice where the restriction is infeasible, then once per round
// where the hull holds the optimum back: PlanOptions::obstacle_refinement_rounds, 8), so the halves
// are the search's own intervals.
inline constexpr int kCertificateSplits = 10;

// Sample intervals over `duration` s such that shapes moving apart at `relative_speed` move
// by at most `resolution` (m) between samples, ceil(duration · speed / (2 resolution)),
// saturated to 1 … 200000 in floating point (a tiny resolution or a huge speed never
// overflows into fewer samples).
int clearance_intervals(double duration, double relative_speed, double resolution);

}  // namespace snapplan::planner
