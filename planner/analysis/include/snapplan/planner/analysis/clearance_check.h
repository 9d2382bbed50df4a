#pragma once
// The FCL clearance check of a planned trajectory (ClearanceReport in plan.h): the real
// vehicle shape, not inflated, along the whole trajectory against every obstacle, moving
// ones at their positions at each time (geometry/clearance.h does the FCL queries).
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"

namespace snapplan::planner {

ClearanceReport check_clearance(const Problem& problem, const Vehicle& vehicle, const VehiclePlan& plan);

}  // namespace snapplan::planner
