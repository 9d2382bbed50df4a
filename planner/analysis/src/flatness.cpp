#include "snapplan/planner/analysis/flatness.h"

#include <algorithm>
#include <cmath>

namespace snapplan::planner {

FlatOutputs flat_outputs(const VehiclePlan& plan, double t) {
  FlatOutputs sigma;
  Eigen::Vector3d* derivatives[] = {&sigma.position, &sigma.velocity, &sigma.acceleration, &sigma.jerk,
                                    &sigma.snap};
  for (int order = 0; order <= 4; ++order)
    for (int a = 0; a < 3; ++a) (*derivatives[order])[a] = plan.axes[a].evaluate(t, order);
  const PiecewisePolynomial& yaw = plan.axis(Axis::kYaw);
  sigma.yaw = yaw.evaluate(t, 0);
  sigma.yaw_rate = yaw.evaluate(t, 1);
  sigma.yaw_acceleration = yaw.evaluate(t, 2);
  return sigma;
}

Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& m) { return {m(2, 1), m(0, 2), m(1, 0)}; }

double FlatState::tilt() const { return std::acos(std::clamp(rotation(2, 2), -1.0, 1.0)); }

FlatnessMap::FlatnessMap(VehicleModel model)
    : model_(std::move(model)), inverse_mixer_(model_.mixer().inverse()) {}

FlatState FlatnessMap::operator()(const FlatOutputs& sigma, const FlatState* previous) const {
  const double m = model_.mass;
  FlatState state;
  const Eigen::Vector3d t = sigma.acceleration + Eigen::Vector3d(0, 0, kGravity);
  const double norm = t.norm();
  if (norm < 1e-9 * kGravity) {
    state.free_fall = true;
    if (previous) state.rotation = previous->rotation;
    return state;  // zero thrust, moments and rotor speeds
  }
  const Eigen::Vector3d z = t / norm;
  const Eigen::Vector3d xc(std::cos(sigma.yaw), std::sin(sigma.yaw), 0.0);
  const Eigen::Vector3d yc(-std::sin(sigma.yaw), std::cos(sigma.yaw), 0.0);
  Eigen::Vector3d y = z.cross(xc);
  if (y.norm() < 1e-9) {
    state.yaw_singular = true;
    y = previous ? Eigen::Vector3d(previous->rotation.col(1) - previous->rotation.col(1).dot(z) * z)
                 : Eigen::Vector3d(z.cross(Eigen::Vector3d::UnitX()));
    if (y.norm() < 1e-9) y = z.cross(Eigen::Vector3d::UnitY());
  }
  y.normalize();
  if (previous && !previous->free_fall && y.dot(previous->rotation.col(1)) < 0.0)
    y = -y;  // continuous choice
  const Eigen::Vector3d x = y.cross(z);
  state.rotation.col(0) = x;
  state.rotation.col(1) = y;
  state.rotation.col(2) = z;
  state.thrust = m * norm;

  // Rates.
  const Eigen::Vector3d& j = sigma.jerk;
  const Eigen::Vector3d zdot = (j - z.dot(j) * z) / norm;  // h_ω
  const double p = -zdot.dot(y), q = zdot.dot(x);
  const double psi_dot = sigma.yaw_rate;
  const double alignment = x.dot(xc);  // x_B·x_C: 0 only at pitch ±90° about x_C
  const double r = std::abs(alignment) > 1e-12 ? (p * z.dot(xc) + psi_dot * y.dot(yc)) / alignment : 0.0;
  state.body_rate = Eigen::Vector3d(p, q, r);

  // Rate derivatives: z̈_B, then ṗ, q̇ from p = −ż·y, q = ż·x, and ṙ from the constraint.
  const Eigen::Vector3d& s = sigma.snap;
  const Eigen::Vector3d zddot = (s - z.dot(s) * z - 2.0 * z.dot(j) * zdot - zdot.dot(j) * z) / norm;
  const Eigen::Vector3d xdot = r * y - q * z, ydot = -r * x + p * z;
  const double p_dot = -zddot.dot(y) - zdot.dot(ydot);
  const double q_dot = zddot.dot(x) + zdot.dot(xdot);
  const Eigen::Vector3d xc_dot = psi_dot * yc, yc_dot = -psi_dot * xc;
  const double r_dot =
      std::abs(alignment) > 1e-12
          ? (p_dot * z.dot(xc) + p * (zdot.dot(xc) + z.dot(xc_dot)) + sigma.yaw_acceleration * y.dot(yc) +
             psi_dot * (ydot.dot(yc) + y.dot(yc_dot)) - r * (xdot.dot(xc) + x.dot(xc_dot))) /
                alignment
          : 0.0;
  state.body_acceleration = Eigen::Vector3d(p_dot, q_dot, r_dot);

  // Euler equations (2.2) and the mixer (2.7).
  const Eigen::Matrix3d& inertia = model_.inertia;
  state.moments = inertia * state.body_acceleration + state.body_rate.cross(inertia * state.body_rate);
  Eigen::Vector4d u;
  u << state.thrust, state.moments;
  state.rotor_speed_squared = inverse_mixer_ * u;
  return state;
}

}  // namespace snapplan::planner
