#pragma once
// The check of a team's separations (PairSeparation in plan.h): every pair of vehicles
// along the whole time both fly, not only at the enforced steps — the real shapes by FCL
// (the verification of thesis §7.2.4 applied to vehicle pairs) and the rule of team.h on
// their centres.
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"

#include <vector>

namespace snapplan::planner {

// One entry per pair (a < b in problem order) whose flights overlap in time; `plans` are
// the vehicles' plans in problem order.
std::vector<PairSeparation> check_separations(const Problem& problem, const std::vector<VehiclePlan>& plans);

}  // namespace snapplan::planner
