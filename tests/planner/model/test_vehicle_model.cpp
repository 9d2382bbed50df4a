// Vehicle models (model/vehicle_model.h, thesis §2.1): the Hummingbird's published constants,
// the mixer (2.7) against the rotor model written out, the hover speed's closed form, inline
// parameters, and every rejected value named by its path.
#include "snapplan/planner/model/vehicle_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace snapplan::planner {
namespace {

// §2.1.2: k_F = 6.11e-8 N/rpm², k_M = 1.5e-9 N m/rpm², 1200–7800 rpm; §7.4: 457 g.
TEST(VehicleModel, HummingbirdHasTheThesisConstants) {
  const VehicleModel model = vehicle_model("hummingbird");
  EXPECT_EQ(model.mass, 0.457);
  EXPECT_EQ(model.thrust_coefficient, 6.11e-8);
  EXPECT_EQ(model.moment_coefficient, 1.5e-9);
  EXPECT_EQ(model.min_rotor_speed, 1200.0);
  EXPECT_EQ(model.max_rotor_speed, 7800.0);
  EXPECT_NEAR(model.hover_rotor_speed(), std::sqrt(0.457 * 9.81 / (4 * 6.11e-8)), 1e-9);
  EXPECT_TRUE(model.validate("m").empty());
  for (std::string_view name : vehicle_model_names()) {
    EXPECT_TRUE(is_known_vehicle_model(name));
    EXPECT_TRUE(vehicle_model(name).validate("m").empty()) << name;
  }
  EXPECT_FALSE(is_known_vehicle_model("nope"));
  EXPECT_THROW(vehicle_model("nope"), std::invalid_argument);
}

// (2.7) written out: u₁ = k_F Σ ω_i², u₂ = L k_F (ω₂² − ω₄²), u₃ = L k_F (ω₃² − ω₁²),
// u₄ = k_M (ω₁² − ω₂² + ω₃² − ω₄²); the mixer's product equals it to rounding.
TEST(VehicleModel, MixerIsTheThesisRotorModel) {
  const VehicleModel model = vehicle_model("kquad1000");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> speed(model.min_rotor_speed, model.max_rotor_speed);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Vector4d squared;
    for (double& s : squared) s = std::pow(speed(rng), 2);
    const Eigen::Vector4d u = model.mixer() * squared;
    const double f = model.thrust_coefficient, l = model.arm_length, m = model.moment_coefficient;
    EXPECT_NEAR(u[0], f * squared.sum(), 1e-12 * u[0]);
    EXPECT_NEAR(u[1], l * f * (squared[1] - squared[3]), 1e-12 * u[0]);
    EXPECT_NEAR(u[2], l * f * (squared[2] - squared[0]), 1e-12 * u[0]);
    EXPECT_NEAR(u[3], m * (squared[0] - squared[1] + squared[2] - squared[3]), 1e-12 * u[0]);
  }
}

// An inline value replaces the preset's and is no longer listed as an estimate.
TEST(VehicleModel, InlineParametersOverrideThePreset) {
  VehicleParameters parameters;
  parameters.mass = 0.07;
  parameters.max_tilt = 0.5;
  const VehicleModel model = vehicle_model("kquad65", parameters);
  EXPECT_EQ(model.mass, 0.07);
  EXPECT_EQ(model.max_tilt, 0.5);
  EXPECT_EQ(std::count(model.estimated.begin(), model.estimated.end(), "max_tilt"), 0);
  const std::vector<std::string> preset_estimates = vehicle_model("kquad65").estimated;
  EXPECT_EQ(std::count(preset_estimates.begin(), preset_estimates.end(), "max_tilt"), 1);
}

TEST(VehicleModel, NonPhysicalValuesAreNamed) {
  VehicleModel model = vehicle_model("hummingbird");
  model.mass = -1.0;
  model.min_rotor_speed = 9000.0;  // above the maximum
  const std::vector<ValidationError> errors = model.validate("vehicles[0].parameters");
  std::vector<std::string> paths;
  for (const ValidationError& e : errors) paths.push_back(e.path);
  EXPECT_NE(std::find(paths.begin(), paths.end(), "vehicles[0].parameters.mass"), paths.end());
  EXPECT_NE(std::find(paths.begin(), paths.end(), "vehicles[0].parameters.min_rotor_speed"), paths.end());
  // A rotor range that cannot lift the vehicle: 4 k_F ω_max² ≤ m g.
  VehicleModel heavy = vehicle_model("hummingbird");
  heavy.mass = 4.0 * heavy.max_rotor_thrust() / kGravity;
  const std::vector<ValidationError> lift = heavy.validate("v");
  ASSERT_EQ(lift.size(), 1u);
  EXPECT_EQ(lift[0].path, "v.max_rotor_speed");
  EXPECT_EQ(lift[0].reason, "four rotors at the maximum speed cannot lift the mass");
}

}  // namespace
}  // namespace snapplan::planner
