#pragma once
// The differential-flatness map of a quadrotor (thesis §2.3.2): from the flat outputs
// σ = (r, ψ) and their derivatives (r up to snap, ψ up to ψ̈) to the attitude R, the body
// rates ω = (p, q, r), their derivatives ω̇, the inputs u₁ (thrust) and u₂..u₄ (moments) and
// the four rotor speeds, by inverting the mixer (2.7).
//
//   t = r̈ + g z_W,  z_B = t/‖t‖,  u₁ = m‖t‖,  x_C = (cos ψ, sin ψ, 0),
//   y_B = z_B × x_C / ‖z_B × x_C‖,  x_B = y_B × z_B,  R = [x_B y_B z_B]              (2.22)
//   ż_B = (j − (z_B·j) z_B)/‖t‖ = h_ω,  p = −h_ω·y_B,  q = h_ω·x_B.
// The yaw rate: the thesis writes r = ψ̇ z_W·z_B, which holds only when x_B·x_C = 1. The
// exact value follows from differentiating the constraint y_B·x_C = 0 (with ẏ_B = −r x_B
// + p z_B and ẋ_C = ψ̇ y_C):  r = (p z_B·x_C + ψ̇ y_B·y_C) / (x_B·x_C).  ω̇ comes from
// differentiating these once more (with z̈_B = (P s − 2 (z_B·j) ż_B − (ż_B·j) z_B)/‖t‖,
// P = I − z_B z_Bᵀ, s the snap); the moments from the Euler equations (2.2),
// u₂..₄ = I ω̇ + ω × I ω. Once more for ω̈ (from the crackle r⁽⁵⁾ and ψ⃛), which gives the
// rate of the inputs u̇ = (m z_B·j, I ω̈ + ω̇ × I ω + ω × I ω̇) and of the rotor speeds²,
// what a motor with lag must follow (the rotor commands of feasibility.h).
//
// Singularities (§2.3.3). z_B ∥ x_C (pitch ±90°): y_B is undefined; where ‖z_B × x_C‖ is
// below 1e-9 the previous sample's y_B, made orthogonal to z_B, is used, and at every
// sample the sign of (x_B, y_B) is chosen continuous with the previous sample (the thesis's
// −x_B/−y_B choice). ‖t‖ → 0 (free fall): attitude is not determined by σ; below 1e-9 g the
// state reports free_fall, keeps the previous attitude, zero rates and zero thrust, and
// never divides by zero.
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/vehicle_model.h"

#include <Eigen/Dense>

#include <array>
#include <cmath>

namespace snapplan::planner {

// The hat map ℝ³ → so(3) (ω̂ v = ω × v) and its inverse, the vee map (§2.3.3).
Eigen::Matrix3d hat(const Eigen::Vector3d& w);
Eigen::Vector3d vee(const Eigen::Matrix3d& m);

struct FlatOutputs {
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero(),
                  acceleration = Eigen::Vector3d::Zero(), jerk = Eigen::Vector3d::Zero(),
                  snap = Eigen::Vector3d::Zero(), crackle = Eigen::Vector3d::Zero();
  double yaw = 0.0, yaw_rate = 0.0, yaw_acceleration = 0.0, yaw_jerk = 0.0;
};

// σ and its derivatives from a plan at time t (clamped to its span).
FlatOutputs flat_outputs(const VehiclePlan& plan, double t);

struct FlatState {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();              // body to world, [x_B y_B z_B]
  Eigen::Vector3d body_rate = Eigen::Vector3d::Zero();                 // ω = (p, q, r), body frame
  Eigen::Vector3d body_acceleration = Eigen::Vector3d::Zero();         // ω̇, body frame
  Eigen::Vector3d body_jerk = Eigen::Vector3d::Zero();                 // ω̈, body frame
  double thrust = 0.0;                                                 // u₁, N
  Eigen::Vector3d moments = Eigen::Vector3d::Zero();                   // u₂, u₃, u₄, N m
  Eigen::Vector4d rotor_speed_squared = Eigen::Vector4d::Zero();       // rpm²; negative: no real speed
  Eigen::Vector4d rotor_speed_squared_rate = Eigen::Vector4d::Zero();  // d/dt of the above, rpm²/s
  bool free_fall = false;     // ‖t‖ ≈ 0: attitude undetermined (see above)
  bool yaw_singular = false;  // z_B ∥ x_C: y_B taken from the previous sample

  // √ of the squared speeds (0 where negative), and their rates (0 where not positive).
  Eigen::Vector4d rotor_speeds() const { return rotor_speed_squared.cwiseMax(0.0).cwiseSqrt(); }
  Eigen::Vector4d rotor_speed_rates() const {
    Eigen::Vector4d rates;
    for (int i = 0; i < 4; ++i) rates[i] = rotor_speed_squared[i] > 0.0 ? signed_rotor_speed_rate(i) : 0.0;
    return rates;
  }
  // ±√|ω²| of rotor i (0..3): negative where no real speed gives the input (infeasible).
  double signed_rotor_speed(int rotor) const {
    const double squared = rotor_speed_squared[rotor];
    return std::copysign(std::sqrt(std::abs(squared)), squared);
  }
  // d/dt of signed_rotor_speed: (dω²/dt) / (2√|ω²|) on either side of zero (0 at ω² = 0,
  // where it has none).
  double signed_rotor_speed_rate(int rotor) const {
    const double root = std::sqrt(std::abs(rotor_speed_squared[rotor]));
    return root > 0.0 ? rotor_speed_squared_rate[rotor] / (2.0 * root) : 0.0;
  }
  double tilt() const;  // angle between z_B and z_W, rad
};

class FlatnessMap {
 public:
  explicit FlatnessMap(VehicleModel model);
  // `previous`: the state of the preceding sample, for the continuous choices above.
  FlatState operator()(const FlatOutputs& sigma, const FlatState* previous = nullptr) const;
  // The attitude alone — R, free_fall, yaw_singular, the same bits as operator() gives, from
  // σ's acceleration and yaw only — which is all a sample passes on to the next one's
  // continuous choices: a chain of samples' attitudes at a fraction of the whole map's cost.
  static FlatState attitude(const FlatOutputs& sigma, const FlatState* previous = nullptr);
  const VehicleModel& model() const { return model_; }

 private:
  VehicleModel model_;
  Eigen::Matrix4d inverse_mixer_;
};

}  // namespace snapplan::planner
