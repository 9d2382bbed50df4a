#pragma once
// Exact time scaling of a whole plan (thesis §6.2.1, §7.2.5) with the checks that change
// under it re-run: the trajectories map exactly (time_scaled(VehiclePlan) in plan.h, each
// axis by polynomial_scaling.h) and the feasibility reports are recomputed.
#include "snapplan/planner/model/plan.h"

namespace snapplan::planner {

// Every vehicle of an optimal plan time-scaled by α about the earliest start (one vehicle:
// its own start; a team: the same origin, so its pairs stay separated and their reports map
// to the scaled times); costs follow
// exactly (recomputed from the coefficients). The corridor and polytope checks carry over
// (time scaling keeps the path); the derivative-bound check is dropped, and the message says
// so, since bounds scale by α⁻ᵈ and are not part of a plan. Feasibility reports are
// recomputed for the scaled plan. Throws std::invalid_argument on
// a bad α or a plan that is not optimal.
Plan time_scaled(const Plan& plan, double alpha);

}  // namespace snapplan::planner
