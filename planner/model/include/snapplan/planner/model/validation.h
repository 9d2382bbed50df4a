#pragma once
// The semantic rules of a plannable problem (the file reader adds the type rules): basis
// orders, keyframe times and fixed values, a unique optimum per axis, corridors, polytopes,
// bounds, vehicle models (their presets and inline parameters), time optimisation,
// obstacles and collision settings. Apart from problem.h because it needs the vehicle
// presets (vehicle_model.h), which themselves describe problems' vehicles.
#include "snapplan/planner/model/problem.h"

#include <vector>

namespace snapplan::planner {

// The most points of one vertex-hull obstacle and faces of one obstacle polytope that a
// problem may have: its hull and its vertex enumeration cost about the cube of these
// (geometry/convex_polytope.h, clearance.h), about 0.1 s at the limits. A hull of v points
// has at most 2v − 4 faces.
inline constexpr int kMaxObstacleVertices = 128;
inline constexpr int kMaxObstacleFaces = 2 * kMaxObstacleVertices;

// The longest vehicle or obstacle id: ids travel in every plan, reply and log line.
inline constexpr size_t kMaxIdLength = 256;

// Every error, each with the JSON path of its field. Empty means the planner will produce a
// unique optimum.
std::vector<ValidationError> validate(const Problem& problem);

}  // namespace snapplan::planner
