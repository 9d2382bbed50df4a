// Vehicle limits inside the QP (MotionLimits, motion_limits.h), keyframe times allocated from
// them (time_allocation.h) and the fastest plan (fastest_durations). References: the closed
// forms of a one-segment rest-to-rest minimum-snap move, a dense scan of the true norms at 10⁵
// points per segment, the polar vertices of the direction set recomputed here by brute force.
#include "snapplan/planner/analysis/flatness.h"
#include "snapplan/planner/formulation/motion_limits.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/problem_builder.h"
#include "snapplan/planner/model/target.h"
#include "snapplan/planner/model/time_allocation.h"
#include "snapplan/planner/model/vehicle_model.h"
#include "snapplan/planner/segment_times.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

namespace snapplan::planner {
namespace {

// s(τ) = 35τ⁴ − 84τ⁵ + 70τ⁶ − 20τ⁷: the one-segment minimum-snap move from rest to rest
// (velocity, acceleration and jerk zero at both ends; the Euler–Lagrange solution has degree
// 7 for any n_p ≥ 8). Peak |s'| = 35/16 at τ = 1/2; peak |s''| found by a dense scan here.
double smoothstep_peak(int order) {
  double peak = 0.0;
  for (int i = 0; i <= 1000000; ++i) {
    const double t = i / 1e6;
    const double value =
        order == 1 ? 140 * std::pow(t, 3) - 420 * std::pow(t, 4) + 420 * std::pow(t, 5) - 140 * std::pow(t, 6)
                   : 420 * t * t - 1680 * std::pow(t, 3) + 2100 * std::pow(t, 4) - 840 * std::pow(t, 5);
    peak = std::max(peak, std::abs(value));
  }
  return peak;
}

// Every error of reading `text`, one "path: reason" line each.
std::string error_lines(const std::string& text) {
  const ProblemReadResult result = read_problem_text(text);
  std::string all;
  for (const auto& e : result.errors) all += e.path + ": " + e.reason + "\n";
  return all;
}

Problem read(const std::string& text) {
  const ProblemReadResult read = read_problem_text(text);
  EXPECT_TRUE(read.errors.empty()) << (read.errors.empty() ? "" : to_string(read.errors.front()));
  return read.problem.value_or(Problem{});
}

// One segment of 2 m along x from rest to rest (velocity, acceleration, jerk 0 at the ends), n_p
// coefficients: with n_p = 8 the eight end conditions leave one polynomial, s(τ) above.
std::string one_segment(const std::string& limits, const std::string& second_time, int coefficients = 8) {
  return R"({"format": "snapplan.problem/1", "basis": {"coefficients": )" + std::to_string(coefficients) +
         R"(}, "time": {"fastest": true}, "vehicles": [{"id": "quad",
      "limits": )" +
         limits + R"(, "keyframes": [{"t": 0, "position": [0, 0, 1]},
      {)" +
         second_time + R"("position": [2, 0, 1]}]}]})";
}

TEST(MotionLimits, TheDirectionSetsInnerRatioIsItsPolarsFarthestVertex) {
  // Brute force: every triple of directions whose plane point keeps all rows is a vertex.
  const auto& d = sphere_directions();
  ASSERT_EQ(d.size(), 162u);
  double farthest = 0.0;
  for (size_t i = 0; i < d.size(); ++i)
    for (size_t j = i + 1; j < d.size(); ++j)
      for (size_t k = j + 1; k < d.size(); ++k) {
        if (d[i].dot(d[j]) < 0.8 || d[i].dot(d[k]) < 0.8) continue;  // vertices join near neighbours
        Eigen::Matrix3d rows;
        rows << d[i].transpose(), d[j].transpose(), d[k].transpose();
        if (std::abs(rows.determinant()) < 1e-9) continue;
        const Eigen::Vector3d v = rows.inverse() * Eigen::Vector3d::Ones();
        bool inside = true;
        for (const auto& e : d) inside = inside && e.dot(v) <= 1.0 + 1e-12;
        if (inside) farthest = std::max(farthest, v.norm());
      }
  EXPECT_NEAR(sphere_inner_ratio(), 1.0 / farthest, 1e-12);
  EXPECT_NEAR(sphere_inner_ratio(), 0.98225, 1e-5);
}

TEST(MotionLimits, FastestOneSegmentMeetsTheClosedFormOfASpeedLimit) {
  // 2 m at ≤ 1.5 m/s, n_p = 8: T = (35/16) d / (ρ v) (e_x is one of the directions, so along x
  // the rows allow exactly ρ v). Bisection to 1e-3 and the search's hull (kFastestRefinementRounds
  // rounds): within 0.5 % (measured 0.03 % for speed, 0.33 % for acceleration).
  const Plan plan = plan_keyframes(read(one_segment(R"({"speed": 1.5})", R"("t": 1, )")));
  ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.message;
  const double exact = 35.0 / 16.0 * 2.0 / (sphere_inner_ratio() * 1.5);
  const double T = plan.vehicles[0].end_time();
  EXPECT_GE(T, exact * (1 - 1e-9));
  EXPECT_LE(T, exact * 1.005);
  EXPECT_EQ(*plan.vehicles[0].constraint_violation.motion_limit, 0.0);
  EXPECT_NEAR(plan.vehicles[0].velocity(T / 2).x(), 2.0 * 35.0 / 16.0 / T, 1e-6);  // still the smoothstep
}

TEST(MotionLimits, FastestOneSegmentMeetsTheClosedFormOfAnAccelerationLimit) {
  const double a = 2.0, d = 2.0;
  const Plan plan = plan_keyframes(read(one_segment(R"({"acceleration": 2.0})", R"("t": 5, )")));
  ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.message;
  const double exact = std::sqrt(smoothstep_peak(2) * d / (sphere_inner_ratio() * a));
  const double T = plan.vehicles[0].end_time();
  EXPECT_GE(T, exact * (1 - 1e-9));
  EXPECT_LE(T, exact * 1.005);
}

// More coefficients leave room to flatten the speed profile: the fastest time falls with n_p,
// never below the bang-coast-bang time of any trajectory (rest_to_rest_time at ρ v, ρ a).
TEST(MotionLimits, MoreCoefficientsAreFasterButNeverBeatBangCoastBang) {
  const double rho = sphere_inner_ratio();
  double previous = std::numeric_limits<double>::infinity();
  for (int coefficients : {8, 10, 12, 14}) {
    const Plan plan = plan_keyframes(
        read(one_segment(R"({"speed": 1.5, "acceleration": 2.0})", R"("t": 1, )", coefficients)));
    ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.message;
    const double T = plan.vehicles[0].end_time();
    EXPECT_GE(T, rest_to_rest_time(2.0, rho * 1.5, rho * 2.0)) << coefficients;
    EXPECT_LT(T, previous * (1 + 1e-3)) << coefficients;
    previous = T;
  }
}

TEST(MotionLimits, BothLimitsGiveTheLongerOfTheTwoTimes) {
  // Allocation (no t): the trapezoid time first, then the fastest search: the binding limit wins.
  const double v = 1.5, a = 2.0, d = 2.0, rho = sphere_inner_ratio();
  const Plan plan = plan_keyframes(read(one_segment(R"({"speed": 1.5, "acceleration": 2.0})", "")));
  ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.message;
  const double exact = std::max(35.0 / 16.0 * d / (rho * v), std::sqrt(smoothstep_peak(2) * d / (rho * a)));
  EXPECT_GE(plan.vehicles[0].end_time(), exact * (1 - 1e-9));
  EXPECT_LE(plan.vehicles[0].end_time(), exact * 1.005);
  EXPECT_NEAR(smoothstep_peak(1), 35.0 / 16.0, 1e-9);  // the reference itself
}

// Validation counts the planes the formulation will make, and bounds them before any is built.
TEST(MotionLimits, PlanesAreCountedAndBoundedBeforeTheyAreBuilt) {
  Vehicle vehicle;
  vehicle.keyframes.resize(4);
  vehicle.limits = {.speed = 1.0, .acceleration = 2.0, .jerk = 3.0, .thrust = true, .tilt = true};
  EXPECT_EQ(motion_limit_constraints(vehicle, 0).size(), 3u * vehicle.limits.planes_per_segment());
  EXPECT_EQ(vehicle.limits.planes_per_segment(), 4 * 162 + 1 + 24);
  std::string keyframes = R"({"t": 0, "position": [0, 0, 1]})";
  for (int k = 1; k <= 300; ++k)
    keyframes += R"(, {"t": )" + std::to_string(k) + R"(, "position": [)" + std::to_string(k) + ", 0, 1]}";
  const std::string errors =
      error_lines(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q", "limits":
      {"speed": 5, "acceleration": 5, "jerk": 50, "thrust": true, "tilt": true}, "keyframes": [)" +
                  keyframes + "]}]}");
  EXPECT_NE(errors.find("vehicles[0].limits: would be 201900 planes"), std::string::npos) << errors;
}

TEST(TimeAllocation, RestToRestTimeIsTheBangCoastBangClosedForm) {
  EXPECT_DOUBLE_EQ(rest_to_rest_time(10.0, 2.0, 1.0), 10.0 / 2.0 + 2.0);  // reaches 2 m/s after 2 m
  EXPECT_DOUBLE_EQ(rest_to_rest_time(1.0, 2.0, 1.0), 2.0);                // triangle: 2 √(d/a)
  EXPECT_DOUBLE_EQ(rest_to_rest_time(4.0, 2.0, 1.0), 4.0);                // both at d = v²/a
}

TEST(TimeAllocation, TheModelsAccelerationIsTheLeastItCanGiveInEveryDirection) {
  Vehicle vehicle;
  const VehicleModel model = vehicle_model(vehicle);
  const double up = 4 * model.max_rotor_thrust() / model.mass - kGravity;
  const double down = kGravity - 4 * model.min_rotor_thrust() / model.mass;
  const double sideways = kGravity * std::tan(model.max_tilt);
  EXPECT_DOUBLE_EQ(*allocation_acceleration(vehicle), std::min({up, down, sideways}));
  vehicle.limits.acceleration = 1.25;
  EXPECT_DOUBLE_EQ(*allocation_acceleration(vehicle), 1.25);
}

TEST(TimeAllocation, KeyframesWithoutTimesGetThemFromTheDistances) {
  const Problem problem = read(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "quad",
      "limits": {"speed": 2, "acceleration": 1}, "keyframes": [{"t": 3, "position": [0, 0, 1]},
      {"position": [10, 0, 1]}, {"position": [10, 1, 1]}, {"position": [10, 1, 1], "yaw": 1}]}]})");
  const auto& k = problem.vehicles[0].keyframes;
  ASSERT_EQ(k.size(), 4u);
  EXPECT_TRUE(problem.vehicles[0].allocate_times);
  EXPECT_DOUBLE_EQ(k[1].time, 3.0 + 7.0);
  EXPECT_DOUBLE_EQ(k[2].time, 10.0 + 2.0);
  EXPECT_DOUBLE_EQ(k[3].time, 12.0 + kStillSegmentFraction * 7.0);  // a turn on the spot
}

TEST(TimeAllocation, WhatItNeedsIsNamed) {
  auto errors = [](const std::string& text) { return error_lines(text); };
  const std::string no_speed = errors(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q",
      "keyframes": [{"position": [0, 0, 1]}, {"position": [1, 0, 1]}]}]})");
  EXPECT_NE(no_speed.find("vehicles[0].limits.speed: is needed to allocate"), std::string::npos) << no_speed;
  const std::string some_times = errors(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q",
      "limits": {"speed": 1}, "keyframes": [{"position": [0, 0, 1]}, {"t": 1, "position": [1, 0, 1]},
      {"position": [2, 0, 1]}]}]})");
  EXPECT_NE(some_times.find("vehicles[0].keyframes[2].t: required field is missing"), std::string::npos)
      << some_times;
  const std::string free_position = errors(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q",
      "limits": {"speed": 1}, "keyframes": [{"position": [0, 0, 1]}, {"position": [1, null, 1]},
      {"position": [2, 0, 1]}]}]})");
  EXPECT_NE(free_position.find("vehicles[0].keyframes[1].position: needs x, y and z"), std::string::npos)
      << free_position;
  const std::string too_fast = errors(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q",
      "limits": {"speed": 1}, "keyframes": [{"t": 0, "position": [0, 0, 1]},
      {"t": 1, "position": [1, 0, 1], "velocity": [3, 0, 0]}, {"t": 2, "position": [2, 0, 1]}]}]})");
  EXPECT_NE(too_fast.find("vehicles[0].keyframes[1].velocity: its norm 3"), std::string::npos) << too_fast;
  const std::string with_total = errors(R"({"format": "snapplan.problem/1",
      "time": {"fastest": true, "optimize": true, "total": 3}, "vehicles": [{"id": "q",
      "limits": {"speed": 1}, "keyframes": [{"t": 0, "position": [0, 0, 1]}, {"t": 1, "position": [1, 0, 1]}]}]})");
  EXPECT_NE(with_total.find("time.total: time.fastest chooses the total"), std::string::npos) << with_total;
}

// Seeded random waypoint chains with every limit: each plan keeps every limit on the true
// norms and cone at 10⁵ points per segment, and the fastest one touches a limit (within the
// approximation's 1.8 % and the search's tolerance).
TEST(MotionLimits, RandomFastestPlansKeepEveryLimitEverywhere) {
  std::mt19937 random(19);
  std::uniform_real_distribution<double> coordinate(-3.0, 3.0);
  for (int trial = 0; trial < 4; ++trial) {
    std::string keyframes;
    const int count = 2 + trial % 3;
    for (int k = 0; k < count; ++k) {
      keyframes += std::string(k ? ", " : "") + "{\"position\": [" + std::to_string(coordinate(random)) +
                   ", " + std::to_string(coordinate(random)) + ", " +
                   std::to_string(2.0 + coordinate(random) / 3) + "]";
      if (k > 0 && k + 1 < count)
        keyframes += R"(, "velocity": [null, null, null], "acceleration": [null, null, null])";
      keyframes += "}";
    }
    const Problem problem = read(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "quad", "limits":
        {"speed": 2.5, "acceleration": 4, "jerk": 20, "thrust": true, "tilt": true}, "keyframes": [)" +
                                 keyframes + "]}]}");
    const Plan plan = plan_keyframes(problem);
    ASSERT_EQ(plan.status, PlanStatus::kOptimal) << trial << ": " << plan.message;
    const VehiclePlan& quad = plan.vehicles[0];
    EXPECT_EQ(*motion_limit_excess(problem.vehicles[0], quad, 100001), 0.0) << trial;
    EXPECT_LE(quad.continuous->certified_excess, 1e-9) << trial;
    // As fast as allowed: some limit is reached, up to what the polyhedra give up (ρ), the
    // search's 1e-3 and the hull's refinement tolerance.
    const Vehicle& vehicle = problem.vehicles[0];
    double nearest = 0.0;
    const VehicleModel model = vehicle_model(vehicle);
    for (int w = 0; w < quad.axes[0].segment_count(); ++w)
      for (int j = 0; j <= 2000; ++j) {
        const double t = quad.axes[0].knots()[w] + quad.axes[0].duration(w) * j / 2000.0;
        const Eigen::Vector3d u = quad.acceleration(t) + kGravity * Eigen::Vector3d::UnitZ();
        nearest = std::max({nearest, quad.velocity(t).norm() / 2.5, quad.acceleration(t).norm() / 4.0,
                            quad.derivative(t, 3).norm() / 20.0,
                            u.norm() / (4 * model.max_rotor_thrust() / model.mass),
                            u.head<2>().norm() / u.z() / std::tan(model.max_tilt)});
      }
    EXPECT_GT(nearest, sphere_inner_ratio() * 0.99) << trial;
  }
}

TEST(MotionLimits, ContinuousIsNeverBelowTheSampledOptimum) {
  // Fixed times, limits binding: the continuous rows restrict more than 8 samples do.
  const std::string text = R"({"format": "snapplan.problem/1", "vehicles": [{"id": "quad",
      "limits": {"speed": 1.8, "acceleration": 3, "guarantee": "GUARANTEE"}, "keyframes": [
      {"t": 0, "position": [0, 0, 1]}, {"t": 1.85, "position": [2, 1, 1], "velocity": [null, null, null]},
      {"t": 3.7, "position": [4, 0, 1]}]}]})";
  auto with = [&](const std::string& guarantee) {
    std::string t = text;
    t.replace(t.find("GUARANTEE"), 9, guarantee);
    return plan_keyframes(read(t));
  };
  const Plan continuous = with("continuous"), sampled = with("samples");
  ASSERT_EQ(continuous.status, PlanStatus::kOptimal) << continuous.message;
  ASSERT_EQ(sampled.status, PlanStatus::kOptimal) << sampled.message;
  EXPECT_GE(continuous.cost, sampled.cost * (1 - 1e-9));
  EXPECT_EQ(*continuous.vehicles[0].constraint_violation.motion_limit, 0.0);
  EXPECT_GT(*sampled.vehicles[0].constraint_violation.motion_limit, 0.0);  // between its samples
}

// Roll, pitch and yaw of R = R_z(ψ) R_x(φ) R_y(θ) (thesis §2.1): R₃₂ = sin φ,
// (R₃₁, R₃₃) = cos φ (−sin θ, cos θ), (R₁₂, R₂₂) = cos φ (−sin ψ, cos ψ).
Eigen::Vector3d z_x_y_angles(const Eigen::Matrix3d& R) {
  return {std::asin(R(2, 1)), std::atan2(-R(2, 0), R(2, 2)), std::atan2(-R(0, 1), R(1, 1))};
}

TEST(AttitudeKeyframes, TheFlatnessMapGivesTheRequestedAttitude) {
  for (const char* thrust : {"", R"(, "thrust": 12.5)"}) {
    const Problem problem = read(std::string(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "quad",
        "keyframes": [{"t": 0, "position": [0, 0, 1]},
        {"t": 1.2, "position": [1, 0.5, 1.2], "yaw": 0.5, "attitude": {"roll": 0.3, "pitch": -0.2)") +
                                 thrust + R"(}},
        {"t": 2.5, "position": [2, 0, 1]}]}]})");
    const Plan plan = plan_keyframes(problem);
    ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.message;
    const FlatnessMap map(vehicle_model(problem.vehicles[0]));
    const FlatState state = map(flat_outputs(plan.vehicles[0], 1.2));
    const Eigen::Vector3d angles = z_x_y_angles(state.rotation);
    EXPECT_NEAR(angles[0], 0.3, 1e-9);
    EXPECT_NEAR(angles[1], -0.2, 1e-9);
    EXPECT_NEAR(angles[2], 0.5, 1e-9);
    const double normalised = state.thrust / map.model().mass;
    if (*thrust)
      EXPECT_NEAR(normalised, 12.5, 1e-9);
    else
      EXPECT_NEAR(plan.vehicles[0].acceleration(1.2).z(), 0.0, 1e-9);  // the default keeps the height
  }
}

TEST(AttitudeKeyframes, ProblemsWithThemAreCheckedWhereTheyAreWritten) {
  auto errors = [](const std::string& keyframe) {
    return error_lines(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q",
        "keyframes": [{"t": 0, "position": [0, 0, 1]}, {"t": 1, "position": [1, 0, 1], )" +
                       keyframe + R"(}, {"t": 2, "position": [2, 0, 1]}]}]})");
  };
  EXPECT_NE(errors(R"("attitude": {"roll": 0.1, "pitch": 0})")
                .find("keyframes[1].attitude: needs this keyframe's yaw"),
            std::string::npos);
  EXPECT_NE(
      errors(R"("yaw": 0, "attitude": {"roll": 2, "pitch": 0})").find("attitude.roll: must be an angle"),
      std::string::npos);
  EXPECT_NE(errors(R"("yaw": 0, "attitude": {"roll": 0, "pitch": 0}, "acceleration": [0, 0, 0])")
                .find("attitude: fixes the acceleration"),
            std::string::npos);
  EXPECT_NE(errors(R"("yaw": 0, "attitude": {"roll": 0})").find("attitude.pitch: required field is missing"),
            std::string::npos);
  EXPECT_EQ(errors(R"("yaw": "hold", "attitude": {"roll": 0, "pitch": 0.1})"), "");
}

std::string intercept_problem(const std::string& intercept) {
  return R"({"format": "snapplan.problem/1", "vehicles": [{"id": "quad",
      "keyframes": [{"t": 0, "position": [0, 0, 2]}], "intercept": )" +
         intercept + "}]}";
}

TEST(Intercept, TheTargetsStateIsTheClosedForm) {
  const InterceptTarget ballistic{{1, 2, 3}, {0.5, -1, 4}, 0.25, TargetMotion::kBallistic};
  const TargetState at = predict(ballistic, 1.25);
  EXPECT_DOUBLE_EQ(at.position.x(), 1.5);
  EXPECT_DOUBLE_EQ(at.position.y(), 1.0);
  EXPECT_DOUBLE_EQ(at.position.z(), 3 + 4 - 0.5 * kGravity);
  EXPECT_DOUBLE_EQ(at.velocity.z(), 4 - kGravity);
  InterceptTarget straight = ballistic;
  straight.motion = TargetMotion::kConstantVelocity;
  EXPECT_DOUBLE_EQ(predict(straight, 1.25).position.z(), 7.0);
}

// The chosen time against a grid search of 801 plans made here from explicit keyframes at the
// closed-form target state: the planner's objective is no worse than the grid's best, and its
// time lies within one grid step of the grid's best time.
TEST(Intercept, TheChosenTimeIsTheBestOfAFineGrid) {
  const double penalty = 10000.0;
  for (const bool match : {false, true}) {
    const Problem problem = read(intercept_problem(
        std::string(
            R"({"target": {"position": [1.5, 0.5, 0.5], "velocity": [-0.3, 0, 6]}, "window": [0.4, 1.2],
            "time_penalty": 10000, "match_velocity": )") +
        (match ? "true" : "false") + "}"));
    const Plan plan = plan_keyframes(problem);
    ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.message;
    const InterceptReport& chosen = *plan.vehicles[0].intercept;
    double best_time = 0.0, best = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 800; ++i) {
      const double T = 0.4 + 0.8 * i / 800.0;
      const TargetState target = predict(problem.vehicles[0].intercept->target, T);
      ProblemBuilder builder;
      VehicleBuilder& quad = builder.vehicle("quad").keyframe(0.0, {0, 0, 2});
      quad.keyframe(T, {target.position.x(), target.position.y(), target.position.z()}).yaw_hold();
      if (match)
        quad.velocity({target.velocity.x(), target.velocity.y(), target.velocity.z()});
      else
        quad.velocity({kFree, kFree, kFree});
      const double objective = plan_keyframes(builder.build()).cost + penalty * T;
      if (objective < best) best = objective, best_time = T;
    }
    EXPECT_LE(chosen.cost + penalty * chosen.time, best * (1 + 1e-9)) << match;
    EXPECT_NEAR(chosen.time, best_time, 0.8 / 800) << match;
    // Velocity free from rest: the spatial-scaling fast path (three unit solves), checked by
    // the grid's explicit plans; matching the velocity: a QP per time.
    EXPECT_EQ(chosen.evaluations == 3, !match) << chosen.evaluations;
    EXPECT_NEAR(plan.vehicles[0].end_time(), chosen.time, 1e-12);
    const Eigen::Vector3d end = plan.vehicles[0].derivative(chosen.time, 0);
    EXPECT_NEAR(end.z(), 0.5 + 6 * chosen.time - 0.5 * kGravity * chosen.time * chosen.time, 1e-9);
    EXPECT_NEAR(plan.vehicles[0].acceleration(chosen.time).norm(), 0.0, 1e-9);  // level
  }
}

TEST(Intercept, AnUnsafeInterceptFallsBackAsSection633Does) {
  // Thresholds the matched catch exceeds: re-planned with the final velocity free.
  const Problem problem = read(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "quad",
      "safety": {"velocity": 4.0, "acceleration": 12.0}, "keyframes": [{"t": 0, "position": [0, 0, 2]}],
      "intercept": {"target": {"position": [1.5, 0.5, 0.5], "velocity": [-0.3, 0, 6]}, "window": [0.4, 1.2]}}]})");
  const Plan plan = plan_keyframes(problem);
  ASSERT_TRUE(plan.vehicles[0].safety);
  EXPECT_FALSE(plan.vehicles[0].safety->planned.safe());
  ASSERT_TRUE(plan.vehicles[0].safety->fallback);
  EXPECT_EQ(plan.vehicles[0].safety->fallback_used, plan.vehicles[0].safety->fallback->safe());
  EXPECT_EQ(plan.status,
            plan.vehicles[0].safety->fallback->safe() ? PlanStatus::kOptimal : PlanStatus::kUnsafe);
}

TEST(Intercept, BadInterceptsAreNamed) {
  auto errors = [](const std::string& intercept, const std::string& extra_keyframe = "") {
    return error_lines(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q",
        "keyframes": [{"t": 0, "position": [0, 0, 2]})" +
                       extra_keyframe + R"(], "intercept": )" + intercept + "}]}");
  };
  const std::string target = R"("target": {"position": [1, 0, 1], "velocity": [0, 0, 1]})";
  EXPECT_NE(errors("{" + target + R"(, "window": [0, 1]})").find("intercept.window[0]: must be at least"),
            std::string::npos);
  EXPECT_NE(errors("{" + target + R"(, "window": [1, 0.5]})").find("intercept.window[1]"), std::string::npos);
  EXPECT_NE(errors("{" + target + R"(, "window": [1, 2]})", R"(, {"t": 1, "position": [1, 0, 1]})")
                .find("keyframes: with an intercept, give only the start keyframe"),
            std::string::npos);
  EXPECT_NE(
      errors(
          R"({"target": {"position": [1, 0, 1], "velocity": [0, 0, 1], "motion": "orbit"}, "window": [1, 2]})")
          .find("target.motion: must be"),
      std::string::npos);
  EXPECT_EQ(errors("{" + target + R"(, "window": [1, 2]})"), "");
  const ProblemReadResult free_start =
      read_problem_text(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q",
      "keyframes": [{"t": 0, "position": [0, null, 2]}], "intercept": {)" +
                        target + R"(, "window": [1, 2]}}]})");
  ASSERT_FALSE(free_start.errors.empty());
  EXPECT_EQ(free_start.errors[0].path, "vehicles[0].keyframes[0].position");
}

// Chains: allocation, the fastest search, segment-time optimisation (the existing optimiser)
// at that total, the fastest search again and a last optimisation at the final total (the
// planner's choose_times). Against the existing optimiser run here on the result: at the
// result's own total it finds (almost) nothing left to gain (0.1 %), and the optimised plan is
// no costlier than the allocation's ratios at the same total.
TEST(TimeAllocation, OptimisedChainsAreAFixedPointOfTheExistingOptimiser) {
  const std::string keyframes = R"([{"position": [0, 0, 1]},
      {"position": [0.5, 0.8, 1.2], "velocity": [null, null, null], "acceleration": [null, null, null]},
      {"position": [1.0, -0.5, 1.0], "velocity": [null, null, null], "acceleration": [null, null, null]},
      {"position": [3.0, 0.2, 1.4], "velocity": [null, null, null], "acceleration": [null, null, null]},
      {"position": [3.5, 1.0, 1.0]}])";
  const Problem optimised = read(R"({"format": "snapplan.problem/1", "time": {"optimize": true},
      "vehicles": [{"id": "quad", "limits": {"speed": 2, "acceleration": 3}, "keyframes": )" +
                                 keyframes + "}]}");
  const Plan plan = plan_keyframes(optimised);
  ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.message;
  const VehiclePlan& quad = plan.vehicles[0];
  ASSERT_TRUE(quad.segment_times);
  EXPECT_EQ(*quad.constraint_violation.motion_limit, 0.0);
  // The existing optimiser from the result's times, at the result's total.
  Vehicle at_result = optimised.vehicles[0];
  const std::vector<double>& knots = quad.axes[0].knots();
  for (size_t k = 0; k < at_result.keyframes.size(); ++k) at_result.keyframes[k].time = knots[k];
  SegmentTimeOptions same;  // as the planner optimises at the limits
  same.refinement.rounds = kFastestRefinementRounds;
  const SegmentTimeOutcome again = optimize_segment_times(at_result, 0, optimised.basis, same);
  ASSERT_TRUE(again.ok()) << again.message;
  EXPECT_GE(again.result.cost, again.result.initial_cost * (1 - 1e-3));
  // The allocation alone (no optimisation), scaled to the same total: no cheaper.
  const Problem allocated = read(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "quad",
      "limits": {"speed": 2, "acceleration": 3}, "keyframes": )" +
                                 keyframes + "}]}");
  Vehicle scaled = allocated.vehicles[0];
  const double factor =
      (knots.back() - knots.front()) / (scaled.keyframes.back().time - scaled.keyframes.front().time);
  for (Keyframe& k : scaled.keyframes)
    k.time = knots.front() + factor * (k.time - scaled.keyframes.front().time);
  SegmentCostFunction allocation_cost(scaled, 0, allocated.basis);
  std::vector<double> durations;
  for (size_t k = 0; k + 1 < scaled.keyframes.size(); ++k)
    durations.push_back(scaled.keyframes[k + 1].time - scaled.keyframes[k].time);
  const DurationGradient at_allocation = allocation_cost.evaluate(durations);
  // (At that total the allocation's ratios may break a limit: then there is nothing to compare.)
  if (at_allocation.ok()) {
    EXPECT_LE(quad.cost, at_allocation.cost * (1 + 1e-9));
  }
}

}  // namespace
}  // namespace snapplan::planner
