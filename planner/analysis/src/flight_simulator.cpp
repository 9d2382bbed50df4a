#include "snapplan/planner/analysis/flight_simulator.h"

#include "snapplan/planner/analysis/flatness.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace snapplan::planner {

namespace {

struct State {
  Eigen::Vector3d position, velocity;
  Eigen::Matrix3d rotation;
  Eigen::Vector3d body_rate;
  Eigen::Vector4d rotor_speed;  // rpm

  State operator+(const State& d) const {
    return {position + d.position, velocity + d.velocity, rotation + d.rotation, body_rate + d.body_rate,
            rotor_speed + d.rotor_speed};
  }
  State operator*(double h) const {
    return {position * h, velocity * h, rotation * h, body_rate * h, rotor_speed * h};
  }
};

// The nearest rotation (polar decomposition by SVD): keeps R in SO(3) against drift.
Eigen::Matrix3d orthonormalized(const Eigen::Matrix3d& r) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

class Quadrotor {
 public:
  Quadrotor(const VehicleModel& model, bool motor_dynamics)
      : model_(model),
        mixer_(model.mixer()),
        inertia_inverse_(model.inertia.inverse()),
        motor_dynamics_(motor_dynamics) {}

  // d/dt of the state under rotor commands (rpm), (2.1)–(2.4) and the motor model.
  // RK4 over one step with the command held; the rotation kept orthonormal.
  State step(const State& state, const Eigen::Vector4d& command, double dt) const {
    const State k1 = derivative(state, command);
    const State k2 = derivative(state + k1 * (dt / 2), command);
    const State k3 = derivative(state + k2 * (dt / 2), command);
    const State k4 = derivative(state + k3 * dt, command);
    State next = state + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    next.rotation = orthonormalized(next.rotation);
    return next;
  }

  State derivative(const State& s, const Eigen::Vector4d& command) const {
    const Eigen::Vector4d speed = motor_dynamics_ ? s.rotor_speed : command;
    const Eigen::Vector4d u = mixer_ * speed.cwiseAbs2();
    State d;
    d.position = s.velocity;
    d.velocity = Eigen::Vector3d(0, 0, -kGravity) + u[0] / model_.mass * s.rotation.col(2);
    d.rotation = s.rotation * hat(s.body_rate);
    d.body_rate = inertia_inverse_ * (u.tail<3>() - s.body_rate.cross(model_.inertia * s.body_rate));
    d.rotor_speed = motor_dynamics_ ? Eigen::Vector4d(model_.motor_gain * (command - s.rotor_speed))
                                    : Eigen::Vector4d::Zero();
    return d;
  }

 private:
  const VehicleModel& model_;
  Eigen::Matrix4d mixer_;
  Eigen::Matrix3d inertia_inverse_;
  bool motor_dynamics_;
};

// The controller of §2.3.3 with the flatness map's feed-forward: position and velocity
// errors to a desired force, its direction and the reference yaw to a desired attitude, the
// attitude and rate errors to moments, and (2.7) inverted to rotor speeds (signed: a
// negative square is kept as a negative speed, for the limits to see).
class Controller {
 public:
  Controller(const VehicleModel& model, const FlightOptions& options)
      : mass_(model.mass),
        inertia_(model.inertia),
        kp_(mass_ * options.position_frequency * options.position_frequency),
        kv_(2.0 * options.damping * mass_ * options.position_frequency),
        kr_(model.inertia * options.attitude_frequency * options.attitude_frequency),
        kw_(model.inertia * 2.0 * options.damping * options.attitude_frequency),
        inverse_mixer_(model.mixer().inverse()) {}

  Eigen::Vector4d rotor_speeds(const State& state, const FlatOutputs& sigma,
                               const FlatState& reference) const {
    const Eigen::Vector3d force = -kp_ * (state.position - sigma.position) -
                                  kv_ * (state.velocity - sigma.velocity) +
                                  mass_ * (sigma.acceleration + Eigen::Vector3d(0, 0, kGravity));
    const Eigen::Matrix3d& r = state.rotation;
    const double thrust = force.dot(r.col(2));
    Eigen::Matrix3d desired = reference.rotation;
    if (force.norm() > 1e-9) {
      const Eigen::Vector3d z = force.normalized();
      const Eigen::Vector3d xc(std::cos(sigma.yaw), std::sin(sigma.yaw), 0.0);
      Eigen::Vector3d y = z.cross(xc);
      if (y.norm() > 1e-9) {
        y.normalize();
        if (y.dot(r.col(1)) < 0.0) y = -y;  // of ±x_B, ±y_B the nearer one (§2.3.3)
        desired << y.cross(z), y, z;
      }
    }
    const Eigen::Vector3d rotation_error = 0.5 * vee(desired.transpose() * r - r.transpose() * desired);
    const Eigen::Vector3d rate_error = state.body_rate - reference.body_rate;
    const Eigen::Vector3d moments = -kr_ * rotation_error - kw_ * rate_error +
                                    inertia_ * reference.body_acceleration +
                                    state.body_rate.cross(inertia_ * state.body_rate);
    Eigen::Vector4d u;
    u << thrust, moments;
    const Eigen::Vector4d squared = inverse_mixer_ * u;
    return squared.cwiseAbs().cwiseSqrt().cwiseProduct(squared.cwiseSign());
  }

 private:
  double mass_;
  Eigen::Matrix3d inertia_;
  double kp_, kv_;
  Eigen::Matrix3d kr_, kw_;
  Eigen::Matrix4d inverse_mixer_;
};

}  // namespace

FlightResult simulate_flight(const VehiclePlan& plan, const VehicleModel& model,
                             const FlightOptions& options) {
  if (!(options.rate_hz >= 500.0) || !std::isfinite(options.rate_hz))
    throw std::invalid_argument("simulate_flight: the rate must be at least 500 Hz");
  if (!(options.position_frequency > 0.0 && options.attitude_frequency > 0.0 && options.damping > 0.0))
    throw std::invalid_argument("simulate_flight: gains must be positive");
  const Controller controller(model, options);
  const FlatnessMap map(model);
  const Quadrotor quadrotor(model, options.motor_dynamics);

  const double t0 = plan.start_time(), duration = plan.end_time() - t0, dt = 1.0 / options.rate_hz;
  FlatOutputs sigma = flat_outputs(plan, t0);
  FlatState reference = map(sigma);
  State state{sigma.position, sigma.velocity, reference.rotation, reference.body_rate,
              reference.rotor_speeds().cwiseMax(model.min_rotor_speed).cwiseMin(model.max_rotor_speed)};

  FlightResult result;
  result.peak_command.setConstant(-INFINITY);
  result.lowest_command.setConstant(INFINITY);
  double squared_error = 0.0;
  const int steps = static_cast<int>(std::ceil(duration / dt - 1e-9));
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(t0 + k * dt, plan.end_time());
    sigma = flat_outputs(plan, t);
    reference = map(sigma, &reference);
    const double error = (state.position - sigma.position).norm();
    squared_error += error * error;
    if (error > result.max_error) {
      result.max_error = error;
      result.max_error_time = t;
    }
    result.final_error = error;
    if (k == steps) {
      if (options.record)
        result.samples.push_back({t, state.position, sigma.position, state.rotor_speed, state.rotor_speed,
                                  std::acos(std::clamp(state.rotation(2, 2), -1.0, 1.0))});
      break;
    }

    Eigen::Vector4d command = controller.rotor_speeds(state, sigma, reference);
    if (options.motor_dynamics && options.motor_lag_feedforward)
      command += reference.rotor_speed_rates() / model.motor_gain;
    result.peak_command = result.peak_command.cwiseMax(command);
    result.lowest_command = result.lowest_command.cwiseMin(command);
    if (options.rotor_limits) {
      const Eigen::Vector4d clamped = command.cwiseMax(model.min_rotor_speed).cwiseMin(model.max_rotor_speed);
      if (clamped != command) result.saturation_time += dt;
      command = clamped;
    } else {
      command = command.cwiseMax(0.0);
    }
    if (options.record)
      result.samples.push_back({t, state.position, sigma.position, state.rotor_speed, command,
                                std::acos(std::clamp(state.rotation(2, 2), -1.0, 1.0))});

    state = quadrotor.step(state, command, dt);
    if (!options.motor_dynamics) state.rotor_speed = command;
  }
  result.steps = steps + 1;
  result.rmse = std::sqrt(squared_error / result.steps);
  return result;
}

std::string FlightResult::report() const {
  std::ostringstream out;
  out << "position error: RMSE " << rmse * 100 << " cm, max " << max_error * 100
      << " cm at t = " << max_error_time << " s, final " << final_error * 100 << " cm (" << steps
      << " steps)\n";
  out << "rotor commands (rpm): highest";
  for (int i = 0; i < 4; ++i) out << " " << peak_command[i];
  out << ", lowest";
  for (int i = 0; i < 4; ++i) out << " " << lowest_command[i];
  out << "\nsaturated " << saturation_time << " s\n";
  return out.str();
}

void write_flight_csv(const std::vector<std::string>& vehicles, const std::vector<FlightResult>& results,
                      std::ostream& out) {
  out << "vehicle,t,x,y,z,x_ref,y_ref,z_ref,error,w1,w2,w3,w4,cmd1,cmd2,cmd3,cmd4,tilt\n"
      << std::setprecision(17);
  for (size_t v = 0; v < results.size(); ++v)
    for (const FlightSample& s : results[v].samples) {
      out << vehicles[v] << "," << s.time;
      for (int a = 0; a < 3; ++a) out << "," << s.position[a];
      for (int a = 0; a < 3; ++a) out << "," << s.reference[a];
      out << "," << (s.position - s.reference).norm();
      for (int i = 0; i < 4; ++i) out << "," << s.rotor_speed[i];
      for (int i = 0; i < 4; ++i) out << "," << s.rotor_command[i];
      out << "," << s.tilt << "\n";
    }
}

}  // namespace snapplan::planner
