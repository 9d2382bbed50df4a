#pragma once
// Pictures of a plan (`snapplan plot`): a self-contained SVG, or an HTML page around it (no
// scripts, fonts or anything from the network).
//
//  - Top (x–y) and side (x–z) views of every vehicle's path (class "path", one per vehicle)
//    with its keyframes ("keyframe"); from the problem, when given: corridors ("corridor", the
//    tube's outline around the line between the keyframes), polytopes ("polytope", the
//    projection of their vertices), obstacles ("obstacle": a rectangle for an axis-aligned
//    box, else the projected hull; a moving one at the start, middle and end of the flight),
//    and the collision steps ("collision-step", the times the obstacle search holds a face).
//  - Time profiles per vehicle: speed, acceleration, thrust, tilt, body rates |(p, q)| and
//    |r|, the four rotor speeds, with the vehicle's limits ("limit" lines) and the stretches
//    where a limit is exceeded ("infeasible").
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"
#include "snapplan/planner/model/vehicle_model.h"

#include <string>
#include <vector>

namespace snapplan::planner {

enum class PlotFormat { kSvg, kHtml };

struct PlotOptions {
  std::string title;          // empty: the plan's status and cost
  int profile_samples = 300;  // per vehicle, over its flight (about 4 px apart)
  int path_samples = 600;     // per vehicle, for the views
};

// `models`: one per vehicle (vehicle_models in dynamics.h). `problem` may be null; its
// vehicles are matched to the plan's by id.
std::string plot_plan(const Plan& plan, const std::vector<VehicleModel>& models, const Problem* problem,
                      PlotFormat format, const PlotOptions& options = {});

}  // namespace snapplan::planner
