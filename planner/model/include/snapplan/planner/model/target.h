#pragma once
// The motion of an intercept target (problem.h, InterceptTarget): closed forms.
//   ballistic:          p(t) = p₀ + v₀ Δ − ½ g Δ² z_W,  v(t) = v₀ − g Δ z_W   (Δ = t − t₀)
//   constant velocity:  p(t) = p₀ + v₀ Δ,               v(t) = v₀
#include "snapplan/planner/model/problem.h"

#include <Eigen/Dense>

namespace snapplan::planner {

struct TargetState {
  Eigen::Vector3d position, velocity;
};
TargetState predict(const InterceptTarget& target, double time);

// The keyframe at `time` of an intercept (problem.h, Intercept): the target's position, its
// velocity (match_velocity) or free, zero acceleration and derivatives up to k_r − 1, yaw held.
Keyframe intercept_keyframe(const Intercept& intercept, double time, const Basis& basis);
// The vehicle with that keyframe after its start keyframe, and no intercept left.
Vehicle with_intercept(const Vehicle& vehicle, double time, const Basis& basis);

}  // namespace snapplan::planner
