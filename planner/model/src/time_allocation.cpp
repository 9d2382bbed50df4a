#include "snapplan/planner/model/time_allocation.h"

#include "snapplan/planner/model/vehicle_model.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace snapplan::planner {

double rest_to_rest_time(double distance, double speed, double acceleration) {
  if (distance >= speed * speed / acceleration) return distance / speed + speed / acceleration;
  return 2.0 * std::sqrt(distance / acceleration);
}

std::optional<double> allocation_acceleration(const Vehicle& vehicle) {
  if (vehicle.limits.acceleration) return vehicle.limits.acceleration;
  try {
    const VehicleModel model = vehicle_model(vehicle);
    const double up = 4.0 * model.max_rotor_thrust() / model.mass - kGravity;
    const double down = kGravity - 4.0 * model.min_rotor_thrust() / model.mass;
    const double sideways = model.max_tilt < std::numbers::pi / 2 ? kGravity * std::tan(model.max_tilt) : up;
    const double least = std::min({up, down, sideways});
    if (!(least > 0.0)) return std::nullopt;
    return least;
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

bool allocate_times(Vehicle& vehicle) {
  const auto acceleration = allocation_acceleration(vehicle);
  const auto& speed = vehicle.limits.speed;
  if (!acceleration || !speed || !(*speed > 0.0) || vehicle.keyframes.size() < 2) return false;
  std::vector<double> durations;
  for (size_t k = 0; k + 1 < vehicle.keyframes.size(); ++k) {
    Eigen::Vector3d step;
    for (int a = 0; a < 3; ++a) {
      const auto& from = vehicle.keyframes[k].fixed[a][0];
      const auto& to = vehicle.keyframes[k + 1].fixed[a][0];
      if (!from || !to) return false;
      step[a] = *to - *from;
    }
    if (!step.allFinite()) return false;
    durations.push_back(rest_to_rest_time(step.norm(), *speed, *acceleration));
  }
  const double longest = *std::max_element(durations.begin(), durations.end());
  if (!(longest > 0.0) || !std::isfinite(longest)) return false;
  for (size_t k = 0; k < durations.size(); ++k)
    vehicle.keyframes[k + 1].time =
        vehicle.keyframes[k].time + std::max(durations[k], kStillSegmentFraction * longest);
  return true;
}

}  // namespace snapplan::planner
