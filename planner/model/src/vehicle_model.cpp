#include "snapplan/planner/model/vehicle_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace snapplan::planner {

namespace {

constexpr std::array<std::string_view, 3> kModelNames = {"hummingbird", "kquad65", "kquad1000"};

VehicleModel hummingbird() {
  VehicleModel model;
  model.name = "hummingbird";
  model.mass = 0.457;
  model.inertia = Eigen::Vector3d(3.9e-3, 4.4e-3, 4.9e-3).asDiagonal();
  model.arm_length = 0.17;
  model.thrust_coefficient = 6.11e-8;
  model.moment_coefficient = 1.5e-9;
  model.motor_gain = 20.0;
  model.min_rotor_speed = 1200.0;
  model.max_rotor_speed = 7800.0;
  model.collision_box = {0.55, 0.55, 0.10};
  model.max_tilt = 60.0 * M_PI / 180.0;
  model.max_body_rate_xy = 10.0;  // rad/s
  model.max_yaw_rate = 5.0;
  model.estimated = {"collision_box.z", "max_tilt", "max_body_rate_xy", "max_yaw_rate"};
  return model;
}

// A vehicle known only by mass and tip-to-tip size (§7.4): the rest scaled from the
// Hummingbird as the header says.
VehicleModel scaled_from_hummingbird(std::string name, double mass, double tip_to_tip) {
  const VehicleModel reference = hummingbird();
  VehicleModel model = reference;
  model.name = std::move(name);
  model.mass = mass;
  model.arm_length = reference.arm_length / 0.55 * tip_to_tip;
  const double inertia_scale = (mass * model.arm_length * model.arm_length) /
                               (reference.mass * reference.arm_length * reference.arm_length);
  model.inertia = reference.inertia * inertia_scale;
  // Same hover speed as a fraction of the range: m g / (4 k_F) = ω_h², ω_h as the Hummingbird's.
  const double hover = reference.hover_rotor_speed();
  model.thrust_coefficient = mass * kGravity / (4.0 * hover * hover);
  model.moment_coefficient =
      reference.moment_coefficient / reference.thrust_coefficient * model.thrust_coefficient;
  model.collision_box = {tip_to_tip, tip_to_tip, reference.collision_box[2] * tip_to_tip / 0.55};
  model.estimated = {"inertia",    "arm_length",       "thrust_coefficient", "moment_coefficient",
                     "motor_gain", "min_rotor_speed",  "max_rotor_speed",    "collision_box.z",
                     "max_tilt",   "max_body_rate_xy", "max_yaw_rate"};
  return model;
}

}  // namespace

double VehicleModel::hover_rotor_speed() const {
  return std::sqrt(mass * kGravity / (4.0 * thrust_coefficient));
}

Eigen::Matrix4d VehicleModel::mixer() const {
  const double f = thrust_coefficient, m = moment_coefficient, fl = thrust_coefficient * arm_length;
  Eigen::Matrix4d mix;
  mix << f, f, f, f,  //
      0, fl, 0, -fl,  //
      -fl, 0, fl, 0,  //
      m, -m, m, -m;
  return mix;
}

std::vector<ValidationError> VehicleModel::validate(const std::string& path) const {
  std::vector<ValidationError> errors;
  auto positive = [&](const char* field, double value) {
    if (!(value > 0.0 && std::isfinite(value)))
      errors.push_back(
          {path + "." + field, "must be a positive finite number, got " + std::to_string(value)});
  };
  positive("mass", mass);
  positive("arm_length", arm_length);
  positive("thrust_coefficient", thrust_coefficient);
  positive("moment_coefficient", moment_coefficient);
  positive("motor_gain", motor_gain);
  positive("max_tilt", max_tilt);
  positive("max_body_rate_xy", max_body_rate_xy);
  positive("max_yaw_rate", max_yaw_rate);
  for (int a = 0; a < 3; ++a)
    positive(("collision_box[" + std::to_string(a) + "]").c_str(), collision_box[a]);
  if (!inertia.allFinite() || (inertia - inertia.transpose()).norm() > 1e-12 * inertia.norm() ||
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly)
              .eigenvalues()
              .minCoeff() <= 0.0)
    errors.push_back({path + ".inertia", "must be symmetric positive definite"});
  if (!(min_rotor_speed >= 0.0 && min_rotor_speed < max_rotor_speed && std::isfinite(max_rotor_speed)))
    errors.push_back({path + ".min_rotor_speed", "the rotor speed range must satisfy 0 <= min < max"});
  else if (mass > 0.0 && thrust_coefficient > 0.0 && !(4.0 * max_rotor_thrust() > mass * kGravity))
    errors.push_back({path + ".max_rotor_speed", "four rotors at the maximum speed cannot lift the mass"});
  return errors;
}

std::span<const std::string_view> vehicle_model_names() { return kModelNames; }

bool is_known_vehicle_model(std::string_view name) {
  return std::find(kModelNames.begin(), kModelNames.end(), name) != kModelNames.end();
}

VehicleModel vehicle_model(std::string_view name) {
  if (name == "hummingbird") return hummingbird();
  if (name == "kquad65") return scaled_from_hummingbird("kquad65", 0.065, 0.21);
  if (name == "kquad1000") return scaled_from_hummingbird("kquad1000", 0.962, 0.67);
  throw std::invalid_argument("unknown vehicle model \"" + std::string(name) + "\"");
}

VehicleModel vehicle_model(const Vehicle& vehicle) {
  return vehicle_model(vehicle.model, vehicle.parameters);
}

VehicleModel vehicle_model(std::string_view name, const VehicleParameters& given) {
  VehicleModel model = vehicle_model(name);
  auto take = [&](const char* name, const auto& value, auto& target) {
    if (!value) return;
    target = *value;
    std::erase_if(model.estimated, [&](const std::string& e) { return e.rfind(name, 0) == 0; });
  };
  take("mass", given.mass, model.mass);
  take("arm_length", given.arm_length, model.arm_length);
  take("thrust_coefficient", given.thrust_coefficient, model.thrust_coefficient);
  take("moment_coefficient", given.moment_coefficient, model.moment_coefficient);
  take("motor_gain", given.motor_gain, model.motor_gain);
  take("min_rotor_speed", given.min_rotor_speed, model.min_rotor_speed);
  take("max_rotor_speed", given.max_rotor_speed, model.max_rotor_speed);
  take("max_tilt", given.max_tilt, model.max_tilt);
  take("max_body_rate_xy", given.max_body_rate_xy, model.max_body_rate_xy);
  take("max_yaw_rate", given.max_yaw_rate, model.max_yaw_rate);
  take("collision_box", given.collision_box, model.collision_box);
  if (given.inertia) {
    model.inertia = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(given.inertia->data());
    std::erase(model.estimated, std::string("inertia"));
  }
  return model;
}

VehicleModel with_margin(VehicleModel model, double margin) {
  if (!(margin > 0.0 && margin <= 1.0))
    throw std::invalid_argument("with_margin: the margin must be in (0, 1]");
  model.max_rotor_speed *= margin;
  model.min_rotor_speed /= margin;
  model.max_tilt *= margin;
  model.max_body_rate_xy *= margin;
  model.max_yaw_rate *= margin;
  return model;
}

}  // namespace snapplan::planner
