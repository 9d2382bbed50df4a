#pragma once
// The closed-loop flight check: a simulator of the thesis's quadrotor model flying a plan
// with the thesis's large-angle controller — the proof that a plan is flyable beyond what
// the flatness map alone says (motor lag, rotor saturation and feedback are in the loop).
//
// Model (§2.1): m r̈ = −m g z_W + u₁ z_B (2.1), I ω̇ = (u₂, u₃, u₄) − ω × I ω (2.2), with
// (u₁..u₄) = mixer · (ω₁², …, ω₄²) (2.3, 2.4, 2.7), Ṙ = R ω̂, and the first-order motor
// model ω̇_i = k_m (ω_i,des − ω_i) where ω_i,des is the command clamped to the rotor range
// (saturation). Integrated by RK4 at the control rate (the command held over each step),
// R re-orthonormalised after each step.
//
// Controller (§2.3.3): e_p = r − r_T, e_v = ṙ − ṙ_T,
//   F_des = −K_p e_p − K_v e_v + m g z_W + m r̈_T,  u₁ = F_des · z_B,  z_B,des = F_des/‖F_des‖,
//   x_C,des from ψ_T, y_B,des = z_B,des × x_C,des / ‖…‖, x_B,des = y_B,des × z_B,des (of ±x_B,
//   ±y_B the one nearer the current attitude), e_R = ½ (R_desᵀ R − Rᵀ R_des)^∨,
//   e_ω = ω − ω_T,  (u₂, u₃, u₄) = −K_R e_R − K_ω e_ω + I ω̇_T + ω × I ω,
// where ω_T and ω̇_T are the flatness map's (the feed-forward; (2.26) is the feedback part),
// and the rotor commands invert the mixer. With `motor_lag_feedforward` each command also gets
// Ω̇_T / k_m, Ω_T the planned rotor speeds (Ω̇_T exact, from the flatness map's rates): the
// first-order motor model inverted, so that the rotors reach the planned speeds on
// time instead of 1/k_m late. The thesis's controller lacks this term; without it a plan at
// its rotor limits is tracked late and the feedback then asks for more than the rotors give. Gains are set
// per vehicle from natural frequencies and a damping ratio: K_p = m ω_p², K_v = 2ζ m ω_p, K_R = I ω_R², K_ω =
// 2ζ I ω_R.
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/vehicle_model.h"

#include <Eigen/Dense>

#include <array>
#include <ostream>
#include <string>
#include <vector>

namespace snapplan::planner {

struct FlightOptions {
  double rate_hz = 1000.0;            // control and integration rate (≥ 500 Hz)
  double position_frequency = 4.0;    // ω_p, rad/s
  double attitude_frequency = 16.0;   // ω_R, rad/s
  double damping = 0.9;               // ζ
  bool motor_dynamics = true;         // false: rotors reach their command at once
  bool motor_lag_feedforward = true;  // false: the thesis's controller alone (see above)
  bool rotor_limits = true;           // false: commands are not clamped to the rotor range
  bool record = false;                // keep every step in FlightResult::samples
};

struct FlightSample {
  double time = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), reference = Eigen::Vector3d::Zero();
  Eigen::Vector4d rotor_speed = Eigen::Vector4d::Zero(), rotor_command = Eigen::Vector4d::Zero();  // rpm
  double tilt = 0.0;
};

struct FlightResult {
  double rmse = 0.0;            // position error, root mean square over the steps, m
  double max_error = 0.0;       // m
  double max_error_time = 0.0;  // s
  double final_error = 0.0;     // at the plan's end, m
  Eigen::Vector4d peak_command = Eigen::Vector4d::Zero();    // largest commanded speed per rotor, rpm
  Eigen::Vector4d lowest_command = Eigen::Vector4d::Zero();  // smallest (negative: thrust < 0 asked), rpm
  double saturation_time = 0.0;  // s during which some command was clamped to the range
  int steps = 0;
  std::vector<FlightSample> samples;  // with FlightOptions::record

  std::string report() const;  // a few lines, for `snapplan fly`
};

// Flies `plan` from its initial state (position, velocity, attitude, rates and rotor speeds
// of the flatness map at t_0). Throws std::invalid_argument for a rate below 500 Hz or
// non-positive gains.
FlightResult simulate_flight(const VehiclePlan& plan, const VehicleModel& model,
                             const FlightOptions& options = {});

// The recorded steps of each flight as CSV, one header
//   vehicle,t,x,y,z,x_ref,y_ref,z_ref,error,w1,w2,w3,w4,cmd1,cmd2,cmd3,cmd4,tilt
// (SI units, rotor speeds in rpm), 17 significant digits; vehicles[i] names results[i].
void write_flight_csv(const std::vector<std::string>& vehicles, const std::vector<FlightResult>& results,
                      std::ostream& out);

}  // namespace snapplan::planner
