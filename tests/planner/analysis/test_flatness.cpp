// The differential-flatness map (thesis §2.3.2) against independent references: hover and
// constant velocity in closed form, R against orthonormality, ω and ω̇ against finite
// differences of R and ω, and an open-loop replay that integrates the rigid-body equations
// (2.1)–(2.2) with the map's inputs and must reproduce the plan. Plus the singularities and
// the vehicle models' validation.
#include "scenarios.h"
#include "snapplan/planner/analysis/flatness.h"
#include "snapplan/planner/analysis/plan_scaling.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/validation.h"
#include "snapplan/planner/polynomial/polynomial_scaling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace snapplan::planner {
namespace {

// Hover and straight flight at constant velocity: u = (mg, 0, 0, 0), every rotor at
// √(mg/(4 k_F)) (≈ 4283 rpm for the Hummingbird), ω = 0, for every yaw.
TEST(Flatness, HoverAndConstantVelocity) {
  const FlatnessMap map(vehicle_model("hummingbird"));
  const double hover = std::sqrt(0.457 * kGravity / (4 * 6.11e-8));
  EXPECT_NEAR(hover, 4283.0, 1.0);
  for (double yaw : {0.0, 0.7, -2.5})
    for (const Eigen::Vector3d& velocity : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.5, -0.5, 0.3)}) {
      FlatOutputs sigma;
      sigma.velocity = velocity;
      sigma.yaw = yaw;
      const FlatState state = map(sigma);
      EXPECT_NEAR(state.thrust, 0.457 * kGravity, 1e-12);
      EXPECT_LT(state.moments.norm(), 1e-15);
      EXPECT_LT(state.body_rate.norm(), 1e-15);
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(state.rotor_speeds()[i], hover, 1e-9 * hover);
      EXPECT_NEAR(state.tilt(), 0.0, 1e-12);
    }
}

// A random plan with yaw: the keyframes at 1 s spacing, positions within ±2 m, yaw ±2 rad.
Plan random_plan(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> position(-2.0, 2.0), yaw(-2.0, 2.0);
  std::vector<Keyframe> keyframes;
  for (int i = 0; i <= 4; ++i) {
    keyframes.push_back(scenarios::point(1.0 * i, position(rng), position(rng), 1 + 0.5 * position(rng)));
    keyframes.back().fixed[3][0] = yaw(rng);
  }
  const Plan plan = plan_keyframes(scenarios::with_rest_ends(keyframes));
  EXPECT_TRUE(plan.ok()) << plan.report();
  return plan;
}

// R is orthonormal with det 1; Rᵀ Ṙ = ω̂ with Ṙ by central differences (h = 1e-5 s:
// truncation ~h² |R⃛| ≈ 1e-9, rounding ~1e-16/h = 1e-11), to 1e-6 relative to |ω| + 1;
// ω̇ against the central difference of ω alike, ω̈ against that of ω̇, and the rate of the
// rotor speeds² against theirs (rounding ~1e-16 |ω²|/h ≈ 1e-4 rpm²/s, against a tolerance
// of 1e-6 of rates ~1e7 rpm²/s). The mixer reproduces u from the speeds².
TEST(Flatness, RotationAndRatesAgreeWithFiniteDifferences) {
  const FlatnessMap map(vehicle_model("hummingbird"));
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Plan plan = random_plan(seed);
    const VehiclePlan& vehicle = plan.vehicles[0];
    const double h = 1e-5;
    for (double t = 0.05; t < vehicle.end_time() - 0.05; t += 0.173) {
      const FlatState at = map(flat_outputs(vehicle, t));
      const FlatState before = map(flat_outputs(vehicle, t - h), &at),
                      after = map(flat_outputs(vehicle, t + h), &at);
      const Eigen::Matrix3d& R = at.rotation;
      EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
      const Eigen::Matrix3d derivative = (after.rotation - before.rotation) / (2 * h);
      const Eigen::Vector3d omega = vee(R.transpose() * derivative);
      EXPECT_LT((omega - at.body_rate).norm(), 1e-6 * (at.body_rate.norm() + 1))
          << "seed " << seed << " t " << t;
      const Eigen::Vector3d omega_dot = (after.body_rate - before.body_rate) / (2 * h);
      EXPECT_LT((omega_dot - at.body_acceleration).norm(), 1e-6 * (at.body_acceleration.norm() + 1))
          << "seed " << seed << " t " << t;
      const Eigen::Vector3d omega_ddot = (after.body_acceleration - before.body_acceleration) / (2 * h);
      EXPECT_LT((omega_ddot - at.body_jerk).norm(), 1e-6 * (at.body_jerk.norm() + 1))
          << "seed " << seed << " t " << t;
      const Eigen::Vector4d squared_rate = (after.rotor_speed_squared - before.rotor_speed_squared) / (2 * h);
      EXPECT_LT((squared_rate - at.rotor_speed_squared_rate).norm(),
                1e-6 * (at.rotor_speed_squared_rate.norm() + 1))
          << "seed " << seed << " t " << t;
      Eigen::Vector4d u;
      u << at.thrust, at.moments;
      EXPECT_LT((map.model().mixer() * at.rotor_speed_squared - u).norm(), 1e-9 * u.norm());
    }
  }
}

// Open-loop replay: integrate m r̈ = −m g z_W + R e_z u₁ (2.1), Ṙ = R ω̂, I ω̇ = u₂..₄ − ω × I ω
// (2.2) by RK4 (step 1e-4 s) with the map's inputs at each stage time, from the plan's state
// at t₀, for 0.5 s: the position must follow the plan to 1e-6 m. Nothing of the map's
// derivation is reused: only its inputs u(t).
TEST(Flatness, OpenLoopReplayReproducesThePlan) {
  const VehicleModel model = vehicle_model("hummingbird");
  const FlatnessMap map(model);
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Plan plan = random_plan(seed);
    const VehiclePlan& vehicle = plan.vehicles[0];
    struct State {
      Eigen::Vector3d r, v;
      Eigen::Matrix3d R;
      Eigen::Vector3d w;
    };
    auto derivative = [&](const State& s, double t) {
      const FlatState input = map(flat_outputs(vehicle, t));
      State d;
      d.r = s.v;
      d.v = Eigen::Vector3d(0, 0, -kGravity) + s.R.col(2) * input.thrust / model.mass;
      d.R = s.R * hat(s.w);
      d.w = model.inertia.inverse() * (input.moments - s.w.cross(model.inertia * s.w));
      return d;
    };
    auto add = [](const State& s, const State& d, double h) {
      return State{s.r + h * d.r, s.v + h * d.v, s.R + h * d.R, s.w + h * d.w};
    };
    const double t0 = 1.3;
    const FlatOutputs start = flat_outputs(vehicle, t0);
    const FlatState initial = map(start);
    State s{start.position, start.velocity, initial.rotation, initial.body_rate};
    const double h = 1e-4;
    double worst = 0.0;
    for (int k = 0; k < 5000; ++k) {
      const double t = t0 + k * h;
      const State k1 = derivative(s, t), k2 = derivative(add(s, k1, h / 2), t + h / 2),
                  k3 = derivative(add(s, k2, h / 2), t + h / 2), k4 = derivative(add(s, k3, h), t + h);
      s = State{s.r + h / 6 * (k1.r + 2 * k2.r + 2 * k3.r + k4.r),
                s.v + h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v),
                s.R + h / 6 * (k1.R + 2 * k2.R + 2 * k3.R + k4.R),
                s.w + h / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w)};
      worst = std::max(worst, (s.r - flat_outputs(vehicle, t + h).position).norm());
    }
    EXPECT_LT(worst, 1e-6) << "seed " << seed;
  }
}

// Temporal scaling (§6.2.1, §7.2.5): slowing a plan by α divides accelerations by α² and
// jerks by α³, so the peak thrust decreases monotonically towards m g and the peak body
// rates towards 0 as α grows. Peaks over 4001 samples per plan (the same relative times for
// every α, so the comparison is exact sample by sample).
TEST(Flatness, SlowerPlansNeedLessThrustAndRotation) {
  const VehicleModel model = vehicle_model("hummingbird");
  const FlatnessMap map(model);
  const Plan plan = random_plan(4);
  double previous_thrust = INFINITY, previous_rate = INFINITY;
  for (double alpha : {1.0, 1.5, 2.0, 4.0, 8.0, 32.0}) {
    const VehiclePlan scaled = time_scaled(plan, alpha).vehicles[0];
    double thrust = 0.0, rate = 0.0;
    FlatState last;
    for (int k = 0; k <= 4000; ++k) {
      const double t = scaled.start_time() + (scaled.end_time() - scaled.start_time()) * k / 4000.0;
      const FlatState state = map(flat_outputs(scaled, t), k > 0 ? &last : nullptr);
      thrust = std::max(thrust, state.thrust);
      rate = std::max(rate, state.body_rate.head<2>().norm());
      last = state;
    }
    EXPECT_LT(thrust, previous_thrust) << alpha;
    EXPECT_LT(rate, previous_rate) << alpha;
    previous_thrust = thrust;
    previous_rate = rate;
  }
  EXPECT_NEAR(previous_thrust, model.mass * kGravity, 1e-3 * model.mass * kGravity);  // α = 32
  EXPECT_LT(previous_rate, 1e-3);
}

// Free fall (r̈ = −g z_W): reported, thrust zero, nothing infinite or NaN.
TEST(Flatness, FreeFallIsReportedNotDividedBy) {
  const FlatnessMap map(vehicle_model("hummingbird"));
  FlatOutputs sigma;
  sigma.acceleration = Eigen::Vector3d(0, 0, -kGravity);
  sigma.jerk = Eigen::Vector3d(1, 0, 0);
  const FlatState state = map(sigma);
  EXPECT_TRUE(state.free_fall);
  EXPECT_EQ(state.thrust, 0.0);
  EXPECT_TRUE(state.rotation.allFinite() && state.body_rate.allFinite() &&
              state.rotor_speed_squared.allFinite());
}

// z_B ∥ x_C (thrust pointing along the heading): y_B comes from the previous sample, so the
// attitude is continuous through the singularity, and nothing is NaN.
TEST(Flatness, PitchNinetyDegreesKeepsThePreviousSide) {
  const FlatnessMap map(vehicle_model("hummingbird"));
  FlatOutputs near;
  near.acceleration = Eigen::Vector3d(20.0, 0, -kGravity + 1e-3);
  const FlatState before = map(near);
  FlatOutputs exact;
  exact.acceleration = Eigen::Vector3d(20.0, 0, -kGravity);
  const FlatState at = map(exact, &before);
  EXPECT_TRUE(at.yaw_singular);
  EXPECT_TRUE(at.rotation.allFinite() && at.body_rate.allFinite());
  EXPECT_LT((at.rotation - before.rotation).norm(), 1e-3);
  EXPECT_NEAR(at.rotation.determinant(), 1.0, 1e-12);
}

// The presets are physical (hover within the rotor range); bad values are named.
TEST(VehicleModels, PresetsAreValidAndBadValuesAreNamed) {
  for (auto name : vehicle_model_names()) {
    const VehicleModel model = vehicle_model(name);
    EXPECT_TRUE(model.validate("model").empty()) << name;
    EXPECT_GT(model.hover_rotor_speed(), model.min_rotor_speed) << name;
    EXPECT_LT(model.hover_rotor_speed(), model.max_rotor_speed) << name;
  }
  EXPECT_THROW(vehicle_model("blimp"), std::invalid_argument);
  VehicleModel bad = vehicle_model("hummingbird");
  bad.mass = -1.0;
  bad.inertia(0, 1) = 1.0;  // not symmetric
  bad.min_rotor_speed = 9000.0;
  const auto errors = bad.validate("vehicles[0].vehicle");
  std::vector<std::string> paths;
  for (const auto& e : errors) paths.push_back(e.path);
  EXPECT_NE(std::find(paths.begin(), paths.end(), "vehicles[0].vehicle.mass"), paths.end());
  EXPECT_NE(std::find(paths.begin(), paths.end(), "vehicles[0].vehicle.inertia"), paths.end());
  EXPECT_NE(std::find(paths.begin(), paths.end(), "vehicles[0].vehicle.min_rotor_speed"), paths.end());
  VehicleModel heavy = vehicle_model("kquad65");
  heavy.mass = 10.0;
  ASSERT_EQ(heavy.validate("m").size(), 1u);
  EXPECT_EQ(heavy.validate("m").front().path, "m.max_rotor_speed");
}

// Inline parameters replace the preset's (and stop being estimates); non-physical ones are
// rejected at the file boundary with their paths.
TEST(VehicleModels, InlineParametersFromTheProblemFile) {
  auto read = [](const std::string& parameters) {
    return read_problem_text(
        R"({"format": "snapplan.problem/1", "vehicles": [{"id": "a", "model": "kquad65",
      "parameters": )" +
        parameters +
        R"(, "keyframes": [{"t": 0, "position": [0, 0, 1]}, {"t": 1, "position": [1, 0, 1]}]}]})");
  };
  const ProblemReadResult good =
      read(R"({"mass": 0.07, "inertia": [1e-5, 1.2e-5, 2e-5], "collision_box": [0.2, 0.2, 0.05]})");
  ASSERT_TRUE(good.problem) << to_string(good.errors.front());
  const VehicleModel model = vehicle_model(good.problem->vehicles[0]);
  EXPECT_EQ(model.mass, 0.07);
  EXPECT_EQ(model.inertia(1, 1), 1.2e-5);
  EXPECT_EQ(model.inertia(0, 1), 0.0);
  EXPECT_EQ(model.collision_box[2], 0.05);
  EXPECT_EQ(std::count(model.estimated.begin(), model.estimated.end(), "inertia"), 0);
  EXPECT_EQ(std::count(model.estimated.begin(), model.estimated.end(), "arm_length"), 1);

  const std::pair<const char*, const char*> bad[] = {
      {R"({"mass": -1})", "vehicles[0].parameters.mass"},
      {R"({"inertia": [[1, 0, 0], [0, -1, 0], [0, 0, 1]]})", "vehicles[0].parameters.inertia"},
      {R"({"inertia": [1, 2]})", "vehicles[0].parameters.inertia"},
      {R"({"min_rotor_speed": 9000})", "vehicles[0].parameters.min_rotor_speed"},
      {R"({"mass": 50})", "vehicles[0].parameters.max_rotor_speed"},
      {R"({"weight": 1})", "vehicles[0].parameters.weight"},
      {R"({"collision_box": [0.2, 0, 0.05]})", "vehicles[0].parameters.collision_box[1]"}};
  for (const auto& [parameters, path] : bad) {
    const ProblemReadResult result = read(parameters);
    ASSERT_FALSE(result.problem) << parameters;
    EXPECT_EQ(result.errors.front().path, path) << parameters << ": " << to_string(result.errors.front());
  }
}

}  // namespace
}  // namespace snapplan::planner
