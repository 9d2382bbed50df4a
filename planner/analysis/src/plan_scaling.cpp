#include "snapplan/planner/analysis/plan_scaling.h"

#include "snapplan/planner/analysis/feasibility.h"
#include "snapplan/planner/model/vehicle_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
  // About the earliest start: a team's relative positions recur at the scaled times.
  double origin = std::numeric_limits<double>::infinity();
  for (const VehiclePlan& vehicle : plan.vehicles) origin = std::min(origin, vehicle.start_time());
  for (VehiclePlan& vehicle : scaled.vehicles) {
    dropped_bound_check |= vehicle.constraint_violation.derivative_bound.has_value() ||
                           vehicle.constraint_violation.motion_limit.has_value();
    dropped_clearance |= vehicle.clearance.has_value();
    const bool had_feasibility = vehicle.feasibility.has_value();
    vehicle = time_scaled(vehicle, alpha, origin);
    if (had_feasibility)
      vehicle.feasibility = analyze_feasibility(vehicle, vehicle_model(vehicle.model, vehicle.parameters));
    scaled.cost += vehicle.cost;
    scaled.yaw_cost += vehicle.yaw_cost;
  }
  // Pairs: the same distances and slacks at the scaled times; the bounds too (the relative
  // speed falls by α as the spacing grows by it).
  if (scaled.team) {
    // Every cost scales by α^(1−2k) (polynomial_scaling.h), so does Σ μ_q J_q.
    scaled.team->weighted_cost *= std::pow(alpha, 1 - 2 * plan.basis.minimize_derivative);
    for (PairSeparation& pair : scaled.team->pairs) {
      pair.distance_time = origin + alpha * (pair.distance_time - origin);
      pair.slack_time = origin + alpha * (pair.slack_time - origin);
      pair.spacing *= alpha;
    }
  }
  std::ostringstream message;
  message << "time-scaled by " << alpha << " from an optimal plan (exact map, no re-solve)";
  if (dropped_bound_check)
    message << "; derivative bounds and motion limits were not re-checked (they scale by alpha^-d)";
  if (dropped_clearance)
    message << "; the obstacle clearance check was dropped (obstacles may move): plan again to check";
  scaled.message = message.str();
  return scaled;
}

}  // namespace snapplan::planner
