#include "snapplan/planner/model/attitude.h"

#include "snapplan/planner/model/vehicle_model.h"

#include <cmath>

namespace snapplan::planner {

Eigen::Vector3d thrust_direction(double roll, double pitch, double yaw) {
  const Eigen::Vector3d in_heading(std::sin(pitch), -std::sin(roll) * std::cos(pitch),
                                   std::cos(roll) * std::cos(pitch));
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * in_heading;
}

Eigen::Vector3d attitude_acceleration(const Attitude& attitude, double yaw) {
  const Eigen::Vector3d z_body = thrust_direction(attitude.roll, attitude.pitch, yaw);
  const double thrust = attitude.thrust.value_or(kGravity / z_body.z());
  return thrust * z_body - kGravity * Eigen::Vector3d::UnitZ();
}

void apply_attitudes(Problem& problem) {
  constexpr int kYaw = static_cast<int>(Axis::kYaw);
  for (Vehicle& vehicle : problem.vehicles)
    for (Keyframe& keyframe : vehicle.keyframes) {
      if (!keyframe.attitude) continue;
      const Eigen::Vector3d acceleration =
          attitude_acceleration(*keyframe.attitude, *keyframe.fixed[kYaw][0]);
      for (int a = 0; a < 3; ++a) keyframe.fixed[a][2] = acceleration[a];
      keyframe.attitude.reset();
    }
}

bool has_attitudes(const Problem& problem) {
  for (const Vehicle& vehicle : problem.vehicles)
    for (const Keyframe& keyframe : vehicle.keyframes)
      if (keyframe.attitude) return true;
  return false;
}

}  // namespace snapplan::planner
