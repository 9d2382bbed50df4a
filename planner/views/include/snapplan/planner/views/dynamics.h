#pragma once
// What a plan asks of its vehicle over time, through the flatness map (analysis/flatness.h):
// the columns of `snapplan sample --dynamics` and the time profiles of `snapplan plot`.
#include "snapplan/planner/analysis/flatness.h"
#include "snapplan/planner/io/sampling.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"
#include "snapplan/planner/model/vehicle_model.h"

#include <vector>

namespace snapplan::planner {

struct PlanModels {
  std::vector<VehicleModel> models;     // one per vehicle, when errors is empty
  std::vector<ValidationError> errors;  // "vehicles[i].model", "vehicles[i].parameters.mass", …
};
// Each vehicle's model: its preset with the plan's inline parameters, validated.
PlanModels vehicle_models(const Plan& plan);

// Flat states along non-decreasing times, each continuous with the one before it (the
// singular-sample choices of flatness.h).
class DynamicsSampler {
 public:
  DynamicsSampler(const VehiclePlan& vehicle, VehicleModel model);
  FlatState at(double t);

 private:
  const VehiclePlan* vehicle_;
  FlatnessMap map_;
  std::optional<FlatState> previous_;
};

// The columns thrust,tilt,p,q,r,u2,u3,u4,rotor1_rpm,…,rotor4_rpm (N, rad, rad/s in the body
// frame, N m, rpm; a negative rotor speed: no real speed gives that input, as in the
// feasibility report). The plan and models must outlive the columns.
ExtraColumns dynamics_columns(const Plan& plan, const std::vector<VehicleModel>& models);

}  // namespace snapplan::planner
