#pragma once
// Vehicle models (thesis §2.1): the rigid body (2.1)–(2.2), the rotor model (2.3)–(2.4),
// the first-order motor model ω̇_i = k_m (ω_i,des − ω_i) with speeds limited to a range,
// the mixer (2.7), a collision box, and attitude limits.
//
// Presets. `hummingbird`: mass, k_F, k_M, k_m and the 1200–7800 rpm range are the thesis's
// (§2.1.2; 457 g and 55 cm tip to tip, §7.4). Its inertia is the thesis's own
// identification of the unloaded vehicle, Table 4.1 (I_xx, I_yy, I_zz = 3.9, 4.4, 4.9 g m²;
// that vehicle carried a gripper, so these are upper bounds for the bare airframe). Its arm
// length L = 0.17 m is (0.55 m tip to tip − an 8 inch = 0.203 m propeller) / 2, which is
// the manufacturer's 34 cm motor-to-motor distance. `kquad65` (65 g, 21 cm) and `kquad1000`
// (962 g, 67 cm) have only mass and size in the thesis (§7.4); everything else about them
// is an ESTIMATE, listed in `estimated`: L from the size with the Hummingbird's proportion
// L / tip-to-tip = 0.31, inertia scaled from the Hummingbird as m L², k_F such that hover
// needs the Hummingbird's hover speed fraction of the rotor range, k_M / k_F as the
// Hummingbird's.
#include "snapplan/planner/model/problem.h"

#include <Eigen/Dense>

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace snapplan::planner {

inline constexpr double kGravity = 9.81;  // m/s², the thesis's g

struct VehicleModel {
  std::string name;
  double mass = 0.0;                                  // kg
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // kg m², body axes x_B, y_B, z_B (2.2)
  double arm_length = 0.0;                            // L, m: rotor axis to centre
  double thrust_coefficient = 0.0;                    // k_F, N/rpm² (2.3)
  double moment_coefficient = 0.0;                    // k_M, N m/rpm² (2.4)
  double motor_gain = 0.0;                            // k_m, 1/s
  double min_rotor_speed = 0.0;                       // rpm
  double max_rotor_speed = 0.0;                       // rpm
  std::array<double, 3> collision_box{};              // l_x, l_y, l_z, m (full lengths)
  double max_tilt = 0.0;                              // rad, angle between z_B and z_W
  double max_body_rate_xy = 0.0;                      // rad/s, |(p, q)|
  double max_yaw_rate = 0.0;                          // rad/s, |r|
  std::vector<std::string> estimated;                 // names of the fields above that are estimates

  // Per-rotor thrust range from the rotor speed range: k_F ω² (2.3).
  double min_rotor_thrust() const { return thrust_coefficient * min_rotor_speed * min_rotor_speed; }
  double max_rotor_thrust() const { return thrust_coefficient * max_rotor_speed * max_rotor_speed; }
  double hover_rotor_speed() const;  // √(m g / (4 k_F)), rpm
  // The mixer (2.7): u = M (ω₁², …, ω₄²), u = (u₁, u₂, u₃, u₄) = (thrust, moments).
  Eigen::Matrix4d mixer() const;
  // Every non-physical value, with `path` + "." + field: non-positive mass, L, k_F, k_M,
  // k_m; inertia not symmetric positive definite; rotor minimum < 0 or ≥ maximum; a rotor
  // range that cannot hover (4 k_F ω_max² ≤ m g); non-positive box or limits.
  std::vector<ValidationError> validate(const std::string& path) const;
};

std::span<const std::string_view> vehicle_model_names();
bool is_known_vehicle_model(std::string_view name);
// The model with every limit tightened to `margin` (0 < margin ≤ 1) of itself: the maximum
// rotor speed, tilt and body rates times margin, the minimum rotor speed divided by it
// (`snapplan plan --fit-limits 0.9`). Throws std::invalid_argument outside (0, 1].
VehicleModel with_margin(VehicleModel model, double margin);

// The preset of that name; throws std::invalid_argument for an unknown one.
VehicleModel vehicle_model(std::string_view name);
// The vehicle's preset with its inline parameters applied (an inline value is no longer an
// estimate). Throws std::invalid_argument for an unknown model.
VehicleModel vehicle_model(const Vehicle& vehicle);
VehicleModel vehicle_model(std::string_view name, const VehicleParameters& parameters);

}  // namespace snapplan::planner
