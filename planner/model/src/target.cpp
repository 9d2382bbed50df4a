#include "snapplan/planner/model/target.h"

#include "snapplan/planner/model/vehicle_model.h"

namespace snapplan::planner {

std::string_view to_string(TargetMotion motion) {
  return motion == TargetMotion::kBallistic ? "ballistic" : "constant_velocity";
}

TargetState predict(const InterceptTarget& target, double time) {
  const double dt = time - target.time;
  const Eigen::Vector3d p0(target.position.data()), v0(target.velocity.data());
  const double gravity = target.motion == TargetMotion::kBallistic ? kGravity : 0.0;
  return {p0 + v0 * dt - 0.5 * gravity * dt * dt * Eigen::Vector3d::UnitZ(),
          v0 - gravity * dt * Eigen::Vector3d::UnitZ()};
}

Keyframe intercept_keyframe(const Intercept& intercept, double time, const Basis& basis) {
  const TargetState target = predict(intercept.target, time);
  Keyframe keyframe;
  keyframe.time = time;
  keyframe.yaw_hold = true;
  for (int a = 0; a < 3; ++a) {
    keyframe.fixed[a][0] = target.position[a];
    if (intercept.match_velocity) keyframe.fixed[a][1] = target.velocity[a];
    for (int order = 2; order < basis.minimize_derivative && order <= kMaxFixedOrder; ++order)
      keyframe.fixed[a][order] = 0.0;
  }
  return keyframe;
}

Vehicle with_intercept(const Vehicle& vehicle, double time, const Basis& basis) {
  Vehicle moved = vehicle;
  moved.keyframes.resize(1);
  moved.keyframes.push_back(intercept_keyframe(*vehicle.intercept, time, basis));
  moved.intercept.reset();
  return moved;
}

}  // namespace snapplan::planner
