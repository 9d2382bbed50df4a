#pragma once
// The semantic rules of a plannable problem (the file reader adds the type rules): basis
// orders, keyframe times and fixed values, a unique optimum per axis, corridors, polytopes,
// bounds, vehicle models (their presets and inline parameters), time optimisation,
// obstacles and collision settings. Apart from problem.h because it needs the vehicle
// presets (vehicle_model.h), which themselves describe problems' vehicles.
#include "snapplan/planner/model/problem.h"

#include <vector>

namespace snapplan::planner {

// Every error, each with the JSON path of its field. Empty means the planner will produce a
// unique optimum.
std::vector<ValidationError> validate(const Problem& problem);

}  // namespace snapplan::planner
