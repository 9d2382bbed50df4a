#include "snapplan/planner/analysis/flatness.h"

#include <algorithm>
#include <cmath>

namespace snapplan::planner {

FlatOutputs flat_outputs(const VehiclePlan& plan, double t) {
  FlatOutputs sigma;
  Eigen::Vector3d* derivatives[] = {&sigma.position, &sigma.velocity, &sigma.acceleration,
                                    &sigma.jerk,     &sigma.snap,     &sigma.crackle};
  for (int order = 0; order <= 5; ++order)
    for (int a = 0; a < 3; ++a) (*derivatives[order])[a] = plan.axes[a].evaluate(t, order);
  const PiecewisePolynomial& yaw = plan.axis(Axis::kYaw);
  sigma.yaw = yaw.evaluate(t, 0);
  sigma.yaw_rate = yaw.evaluate(t, 1);
  sigma.yaw_acceleration = yaw.evaluate(t, 2);
  sigma.yaw_jerk = yaw.evaluate(t, 3);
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

namespace {

// R = [x_B y_B z_B] (2.22) into state.rotation (x_C = (cos ψ, sin ψ, 0)), with the singular and continuous
// choices of flatness.h; returns ‖t‖, or 0 in free fall (state.free_fall, the previous attitude kept).
double set_attitude(const FlatOutputs& sigma, const Eigen::Vector3d& xc, const FlatState* previous,
                    FlatState& state) {
  const Eigen::Vector3d t = sigma.acceleration + Eigen::Vector3d(0, 0, kGravity);
  const double norm = t.norm();
  if (norm < 1e-9 * kGravity) {
    state.free_fall = true;
    if (previous) state.rotation = previous->rotation;
    return 0.0;
  }
  const Eigen::Vector3d z = t / norm;  // a division: exactly z_W at hover, where acos (tilt) is steep
  Eigen::Vector3d y = z.cross(xc);
  double y_norm = y.norm();
  if (y_norm < 1e-9) {
    state.yaw_singular = true;
    y = previous ? Eigen::Vector3d(previous->rotation.col(1) - previous->rotation.col(1).dot(z) * z)
                 : Eigen::Vector3d(z.cross(Eigen::Vector3d::UnitX()));
    if (y.norm() < 1e-9) y = z.cross(Eigen::Vector3d::UnitY());
    y_norm = y.norm();
  }
  y *= 1.0 / y_norm;
  if (previous && !previous->free_fall && y.dot(previous->rotation.col(1)) < 0.0)
    y = -y;  // continuous choice
  state.rotation.col(0) = y.cross(z);
  state.rotation.col(1) = y;
  state.rotation.col(2) = z;
  return norm;
}

// (v·x_C, v·y_C). The yaw constraint needs these of body axes and their derivatives v, and
// the same against the derivatives of x_C and y_C — ψ̇ y_C, −ψ̇ x_C, ψ̈ y_C − ψ̇² x_C and
// −ψ̈ x_C − ψ̇² y_C — which are combinations of the two: a projection onto the heading plane
// (x_C and y_C have no z) serves every one.
Eigen::Vector2d heading_components(const Eigen::Vector3d& v, const Eigen::Vector3d& xc,
                                   const Eigen::Vector3d& yc) {
  return {v.x() * xc.x() + v.y() * xc.y(), v.x() * yc.x() + v.y() * yc.y()};
}

}  // namespace

FlatState FlatnessMap::attitude(const FlatOutputs& sigma, const FlatState* previous) {
  FlatState state;
  set_attitude(sigma, Eigen::Vector3d(std::cos(sigma.yaw), std::sin(sigma.yaw), 0.0), previous, state);
  return state;
}

FlatState FlatnessMap::operator()(const FlatOutputs& sigma, const FlatState* previous) const {
  const double m = model_.mass;
  FlatState state;
  const double cos_yaw = std::cos(sigma.yaw), sin_yaw = std::sin(sigma.yaw);
  const Eigen::Vector3d xc(cos_yaw, sin_yaw, 0.0), yc(-sin_yaw, cos_yaw, 0.0);
  const double norm = set_attitude(sigma, xc, previous, state);
  if (norm == 0.0) return state;  // free fall: zero thrust, moments and rotor speeds
  const Eigen::Vector3d x = state.rotation.col(0), y = state.rotation.col(1), z = state.rotation.col(2);
  state.thrust = m * norm;
  // Divisions by ‖t‖ and by x_B·x_C as products with their reciprocals: a division's latency
  // is several products' and the map's chain runs through each.
  const double inverse_norm = 1.0 / norm;

  // Rates.
  const Eigen::Vector3d& j = sigma.jerk;
  const Eigen::Vector3d zdot = (j - z.dot(j) * z) * inverse_norm;  // h_ω
  const double p = -zdot.dot(y), q = zdot.dot(x);
  const double psi_dot = sigma.yaw_rate;
  const auto heading = [&xc, &yc](const Eigen::Vector3d& v) { return heading_components(v, xc, yc); };
  const Eigen::Vector2d hx = heading(x), hy = heading(y), hz = heading(z);
  const double alignment = hx[0];  // x_B·x_C: 0 only at pitch ±90° about x_C
  const double inverse_alignment = std::abs(alignment) > 1e-12 ? 1.0 / alignment : 0.0;
  const double r = (p * hz[0] + psi_dot * hy[1]) * inverse_alignment;
  state.body_rate = Eigen::Vector3d(p, q, r);

  // Rate derivatives: z̈_B, then ṗ, q̇ from p = −ż·y, q = ż·x, and ṙ from the constraint.
  const Eigen::Vector3d& s = sigma.snap;
  const Eigen::Vector3d zddot = (s - z.dot(s) * z - 2.0 * z.dot(j) * zdot - zdot.dot(j) * z) * inverse_norm;
  const Eigen::Vector3d xdot = r * y - q * z, ydot = -r * x + p * z;
  const double p_dot = -zddot.dot(y) - zdot.dot(ydot);
  const double q_dot = zddot.dot(x) + zdot.dot(xdot);
  const double psi_ddot = sigma.yaw_acceleration, psi_dot2 = psi_dot * psi_dot;
  const Eigen::Vector2d hxdot = heading(xdot), hydot = heading(ydot), hzdot = heading(zdot);
  const double a_dot = hxdot[0] + psi_dot * hx[1];  // d/dt (x_B·x_C)
  const double r_dot = (p_dot * hz[0] + p * (hzdot[0] + psi_dot * hz[1]) + psi_ddot * hy[1] +
                        psi_dot * (hydot[1] - psi_dot * hy[0]) - r * a_dot) *
                       inverse_alignment;
  state.body_acceleration = Eigen::Vector3d(p_dot, q_dot, r_dot);

  // Once more: z⃛_B from differentiating ‖t‖ z̈_B (c the crackle), ẍ_B and ÿ_B from ω, then
  // p̈, q̈ and r̈ = (B̈ − 2 ṙ Ȧ − r Ä)/A for the constraint r A = B above (A = x_B·x_C).
  const Eigen::Vector3d& c = sigma.crackle;
  const Eigen::Vector3d zdddot = (c - (z.dot(c) + 2.0 * zdot.dot(s) + zddot.dot(j)) * z -
                                  3.0 * (z.dot(s) + zdot.dot(j)) * zdot - 3.0 * z.dot(j) * zddot) *
                                 inverse_norm;
  const Eigen::Vector3d xddot = r_dot * y + r * ydot - q_dot * z - q * zdot;
  const Eigen::Vector3d yddot = -r_dot * x - r * xdot + p_dot * z + p * zdot;
  const double p_ddot = -zdddot.dot(y) - 2.0 * zddot.dot(ydot) - zdot.dot(yddot);
  const double q_ddot = zdddot.dot(x) + 2.0 * zddot.dot(xdot) + zdot.dot(xddot);
  double r_ddot = 0.0;
  if (std::abs(alignment) > 1e-12) {
    const double zddot_xc = heading(zddot)[0], yddot_yc = heading(yddot)[1], xddot_xc = heading(xddot)[0];
    const double b_ddot =
        p_ddot * hz[0] + 2.0 * p_dot * (hzdot[0] + psi_dot * hz[1]) +
        p * (zddot_xc + 2.0 * psi_dot * hzdot[1] + psi_ddot * hz[1] - psi_dot2 * hz[0]) +
        sigma.yaw_jerk * hy[1] + 2.0 * psi_ddot * (hydot[1] - psi_dot * hy[0]) +
        psi_dot * (yddot_yc - 2.0 * psi_dot * hydot[0] - psi_ddot * hy[0] - psi_dot2 * hy[1]);
    const double a_ddot = xddot_xc + 2.0 * psi_dot * hxdot[1] + psi_ddot * hx[1] - psi_dot2 * hx[0];
    r_ddot = (b_ddot - 2.0 * r_dot * a_dot - r * a_ddot) * inverse_alignment;
  }
  state.body_jerk = Eigen::Vector3d(p_ddot, q_ddot, r_ddot);

  // Euler equations (2.2) and the mixer (2.7), and their rates.
  const Eigen::Matrix3d& inertia = model_.inertia;
  const Eigen::Vector3d& omega = state.body_rate;
  const Eigen::Vector3d& omega_dot = state.body_acceleration;
  state.moments = inertia * omega_dot + omega.cross(inertia * omega);
  Eigen::Vector4d u, u_dot;
  u << state.thrust, state.moments;
  u_dot << m * z.dot(j),
      inertia * state.body_jerk + omega_dot.cross(inertia * omega) + omega.cross(inertia * omega_dot);
  state.rotor_speed_squared = inverse_mixer_ * u;
  state.rotor_speed_squared_rate = inverse_mixer_ * u_dot;
  return state;
}

}  // namespace snapplan::planner
