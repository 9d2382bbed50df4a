// The closed-loop flight check (flight_simulator.h): hover holds exactly; with ideal
// actuators the loop tracks to the zero-order-hold error, which halves with the step (an
// independent check that simulator, controller and flatness map agree); a gentle plan is
// tracked to under 1 cm with motor lag and rotor limits; the §6.3.2 hoop manoeuvre is
// reported (and tracked within the thesis's measured 8 cm); a plan whose rotors the
// feasibility report finds out of range saturates in flight.
#include "scenarios.h"
#include "snapplan/planner/analysis/feasibility.h"
#include "snapplan/planner/analysis/flight_simulator.h"
#include "snapplan/planner/keyframe_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

namespace snapplan::planner {
namespace {

using scenarios::point;

VehiclePlan plan_of(const Problem& problem) {
  const Plan plan = plan_keyframes(problem);
  EXPECT_TRUE(plan.ok()) << plan.report();
  return plan.vehicles.at(0);
}

// A gentle plan: 2.2 m in 4 s through a keyframe, peak speed ≈ 1 m/s.
Problem gentle() {
  return scenarios::with_rest_ends({point(0, 0, 0, 1), point(2, 1, 0.5, 1.2), point(4, 2, 0, 1)});
}

TEST(FlightSimulator, HoverStaysAtHover) {
  const VehicleModel model = vehicle_model("hummingbird");
  const FlightResult flight =
      simulate_flight(plan_of(scenarios::with_rest_ends({point(0, 1, 1, 1), point(2, 1, 1, 1)})), model);
  EXPECT_LT(flight.max_error, 1e-12);
  EXPECT_EQ(flight.saturation_time, 0.0);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(flight.peak_command[i], model.hover_rotor_speed(), 1e-6);
  EXPECT_EQ(flight.steps, 2001);  // 1 kHz over 2 s, both ends
}

// Ideal actuators (no motor lag, no limits): the only error left is the command held over
// each step, O(dt) — below 0.1 mm at 1 kHz, and halving the step halves it (ratio 2 ± 10 %).
TEST(FlightSimulator, IdealActuatorsTrackToTheHoldError) {
  const VehicleModel model = vehicle_model("hummingbird");
  const VehiclePlan plan = plan_of(gentle());
  FlightOptions options{.motor_dynamics = false, .rotor_limits = false};
  const FlightResult coarse = simulate_flight(plan, model, options);
  options.rate_hz = 2000.0;
  const FlightResult fine = simulate_flight(plan, model, options);
  EXPECT_LT(coarse.max_error, 1e-4);
  EXPECT_NEAR(coarse.max_error / fine.max_error, 2.0, 0.2);
}

TEST(FlightSimulator, GentlePlanIsTrackedToUnderOneCentimetre) {
  const VehicleModel model = vehicle_model("hummingbird");
  const FlightResult flight = simulate_flight(plan_of(gentle()), model);
  EXPECT_LT(flight.rmse, 0.01);
  EXPECT_EQ(flight.saturation_time, 0.0);
}

// §6.3.2, the thesis's worst case (Δy = 0.4 m): the real vehicle stayed within 8 cm
// (Fig. 6.5); our model has no disturbance, so it must do no worse. The report names the
// tilt the plan needs (≈ 79°) beyond the preset's 60° estimate, and the rotors stay in range
// in the report and in flight.
TEST(FlightSimulator, ThrownHoopManoeuvreIsReported) {
  const VehicleModel model = vehicle_model("hummingbird");
  const VehiclePlan plan = plan_of(scenarios::thrown_hoop(1.6, 0.4, 0.4));
  const FlightResult flight = simulate_flight(plan, model, {.record = true});
  EXPECT_LT(flight.max_error, 0.08);
  EXPECT_EQ(flight.saturation_time, 0.0);
  EXPECT_EQ(plan.feasibility->find("tilt")->verdict, Verdict::kInfeasible);
  for (const char* rotor :
       {"rotor_1_speed_max", "rotor_2_speed_max", "rotor_3_speed_max", "rotor_4_speed_max"})
    EXPECT_EQ(plan.feasibility->find(rotor)->verdict, Verdict::kFeasible);
  std::ostringstream csv;
  write_flight_csv({"quad"}, {flight}, csv);
  const std::string text = csv.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + flight.steps);
}

// 2 m in 0.6 s: the report finds the rotors out of range; in flight the commands are
// clamped (saturation) and the tracking error grows to many centimetres.
TEST(FlightSimulator, InfeasibleRotorSpeedsSaturateInFlight) {
  const VehicleModel model = vehicle_model("hummingbird");
  const VehiclePlan plan = plan_of(scenarios::with_rest_ends({point(0, 0, 0, 1), point(0.6, 2, 0, 1)}));
  EXPECT_EQ(plan.feasibility->find("rotor_1_speed_max")->verdict, Verdict::kInfeasible);
  const FlightResult flight = simulate_flight(plan, model);
  EXPECT_GT(flight.saturation_time, 0.05);
  EXPECT_GT(flight.peak_command.maxCoeff(), model.max_rotor_speed);
  EXPECT_GT(flight.max_error, 0.05);
}

// Fitted to 90 % of its limits — rotor commands Ω + Ω̇/k_m included — the 2 m sideways move
// flies without a clamped command, and the motor-lag feed-forward tracks it to a fraction of
// a millimetre; the thesis's controller alone tracks it late by centimetres.
TEST(FlightSimulator, AMarginFittedPlanFliesUnsaturatedWithTheLagFeedForward) {
  const VehicleModel model = vehicle_model("hummingbird");
  VehiclePlan plan = plan_of(scenarios::with_rest_ends({point(0, 0, 0, 1), point(0.6, 2, 0, 1)}));
  fit_to_limits(plan, with_margin(model, 0.9));
  const FlightResult flight = simulate_flight(plan, model);
  EXPECT_EQ(flight.saturation_time, 0.0);
  EXPECT_GE(flight.lowest_command.minCoeff(), model.min_rotor_speed);
  EXPECT_LT(flight.max_error, 1e-3);
  const FlightResult thesis = simulate_flight(plan, model, {.motor_lag_feedforward = false});
  EXPECT_GT(thesis.max_error, 10 * flight.max_error);
}

TEST(FlightSimulator, BadOptionsAreRejected) {
  const VehiclePlan plan = plan_of(gentle());
  const VehicleModel model = vehicle_model("hummingbird");
  EXPECT_THROW(simulate_flight(plan, model, {.rate_hz = 100.0}), std::invalid_argument);
  EXPECT_THROW(simulate_flight(plan, model, {.damping = 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::planner
