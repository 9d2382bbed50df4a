#include "snapplan/planner/analysis/plan_scaling.h"

#include "snapplan/planner/analysis/feasibility.h"
#include "snapplan/planner/model/vehicle_model.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace snapplan::planner {

Plan time_scaled(const Plan& plan, double alpha) {
  if (!plan.ok()) throw std::invalid_argument("time_scaled: only an optimal plan can be scaled");
  if (!(alpha > 0.0) || !std::isfinite(alpha))
    throw std::invalid_argument("time_scaled: the time scale must be positive and finite");
  Plan scaled = plan;
  scaled.cost = 0.0;
  scaled.yaw_cost = 0.0;
  bool dropped_bound_check = false, dropped_clearance = false;
  for (VehiclePlan& vehicle : scaled.vehicles) {
    dropped_bound_check |= vehicle.constraint_violation.derivative_bound.has_value();
    dropped_clearance |= vehicle.clearance.has_value();
    const bool had_feasibility = vehicle.feasibility.has_value();
    vehicle = time_scaled(vehicle, alpha);
    if (had_feasibility)
      vehicle.feasibility = analyze_feasibility(vehicle, vehicle_model(vehicle.model, vehicle.parameters));
    scaled.cost += vehicle.cost;
    scaled.yaw_cost += vehicle.yaw_cost;
  }
  std::ostringstream message;
  message << "time-scaled by " << alpha << " from an optimal plan (exact map, no re-solve)";
  if (dropped_bound_check) message << "; derivative bounds were not re-checked (they scale by alpha^-d)";
  if (dropped_clearance)
    message << "; the obstacle clearance check was dropped (obstacles may move): plan again to check";
  scaled.message = message.str();
  return scaled;
}

}  // namespace snapplan::planner
