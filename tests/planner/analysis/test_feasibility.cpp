// The feasibility report (feasibility.h) against independent references: Bernstein forms
// against direct evaluation, certified maxima against closed forms and brute-force dense
// sampling, the sampled flatness-map peaks against dense sampling, a thrust violation
// against where a dense scan finds it, the minimal time scale against its defining
// property, and the §6.3.3 safety fallback.
#include "scenarios.h"
#include "snapplan/planner/analysis/feasibility.h"
#include "snapplan/planner/analysis/flatness.h"
#include "snapplan/planner/analysis/plan_scaling.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/polynomial/bernstein.h"
#include "snapplan/planner/polynomial/polynomial_scaling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace snapplan::planner {
namespace {

using scenarios::point;

Plan plan_of(const Problem& problem) {
  Plan plan = plan_keyframes(problem);
  EXPECT_TRUE(plan.ok()) << plan.report();
  return plan;
}

// Random keyframes 1 s apart within ±2 m, yaw ±2 rad, at rest at both ends.
Problem random_problem(unsigned seed, int segments) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> position(-2.0, 2.0), yaw(-2.0, 2.0);
  std::vector<Keyframe> keyframes;
  for (int i = 0; i <= segments; ++i) {
    keyframes.push_back(point(1.0 * i, position(rng), position(rng), 1 + 0.5 * position(rng)));
    keyframes.back().fixed[3][0] = yaw(rng);
  }
  return scenarios::with_rest_ends(keyframes);
}

// A Bernstein form of a segment derivative equals the plan's own evaluation (1e-11 relative
// to the largest value: the conversion is a projection and a convex elevation, no
// cancellation); products and sums equal the pointwise products and sums.
TEST(Bernstein, SegmentFormsAndArithmeticMatchEvaluation) {
  const Plan plan = plan_of(random_problem(3, 3));
  const PiecewisePolynomial& x = plan.vehicles[0].axis(Axis::kX);
  const PiecewisePolynomial& y = plan.vehicles[0].axis(Axis::kY);
  for (int w = 0; w < 3; ++w)
    for (int d = 0; d <= 5; ++d) {
      const BernsteinPolynomial bx = BernsteinPolynomial::from_segment(x, w, d);
      const BernsteinPolynomial by = BernsteinPolynomial::from_segment(y, w, d);
      const BernsteinPolynomial sum = bx * bx + by * 2.0;
      double scale = 1.0;
      for (double u = 0.0; u <= 1.0; u += 0.01)
        scale = std::max(scale, std::abs(x.evaluate_segment(w, u * x.duration(w), d)));
      for (double u = 0.0; u <= 1.0; u += 0.037) {
        const double fx = x.evaluate_segment(w, u * x.duration(w), d),
                     fy = y.evaluate_segment(w, u * y.duration(w), d);
        EXPECT_NEAR(bx(u), fx, 1e-11 * scale) << w << " " << d << " " << u;
        EXPECT_NEAR(sum(u), fx * fx + 2 * fy, 1e-10 * scale * scale);
      }
    }
}

// Certified maxima of random polynomials (degree 4..26, coefficients ±1): the value is
// attained, no point of a 10⁵-point scan exceeds the bound, and bound − value ≤ tolerance;
// and with a value known from another segment.
TEST(Bernstein, CertifiedMaximumBracketsTheDenseMaximum) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coefficient(-1.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    const int degree = 4 + trial % 23;
    Eigen::VectorXd b(degree + 1);
    for (int k = 0; k <= degree; ++k) b[k] = coefficient(rng);
    const BernsteinPolynomial f(b);
    const double tolerance = 1e-10;
    const CertifiedExtremum high = certified_maximum(f, tolerance), low = certified_minimum(f, tolerance);
    double dense_max = -INFINITY, dense_min = INFINITY;
    for (int i = 0; i <= 100000; ++i) {
      const double v = f(i / 100000.0);
      dense_max = std::max(dense_max, v);
      dense_min = std::min(dense_min, v);
    }
    EXPECT_NEAR(f(high.u), high.value, 1e-14);
    EXPECT_LE(high.bound - high.value, tolerance);
    EXPECT_GE(high.bound, dense_max - 1e-15);
    EXPECT_GE(high.value, dense_max - tolerance);
    EXPECT_LE(low.bound, dense_min + 1e-15);
    EXPECT_LE(low.value, dense_min + tolerance);
    // With a value known from elsewhere: above the maximum, the search stops once nothing can
    // beat it (bound ≤ known + tolerance, still above the scan); below it, the result is the
    // search without one.
    const double above = dense_max + 0.1;
    const CertifiedExtremum pruned = certified_maximum(f, tolerance, above);
    EXPECT_LE(pruned.bound, above + tolerance);
    EXPECT_GE(pruned.bound, dense_max - 1e-15);
    const CertifiedExtremum below = certified_maximum(f, tolerance, dense_min - 1.0);
    EXPECT_EQ(below.value, high.value);
    EXPECT_EQ(below.bound, high.bound);
  }
}

// Hover: thrust m g exactly, every rotor at the hover speed, no rotation; feasible.
TEST(Feasibility, HoverIsFeasibleAtTheHoverSpeed) {
  const VehicleModel model = vehicle_model("hummingbird");
  const Plan plan = plan_of(scenarios::with_rest_ends({point(0, 1, 2, 1), point(2, 1, 2, 1)}));
  const FeasibilityReport& report = *plan.vehicles[0].feasibility;
  EXPECT_EQ(report.verdict, Verdict::kFeasible);
  EXPECT_NEAR(report.find("thrust_max")->value, model.mass * kGravity, 1e-12);
  EXPECT_NEAR(report.find("thrust_min")->value, model.mass * kGravity, 1e-12);
  EXPECT_LT(report.find("speed")->value, 1e-12);
  EXPECT_LT(report.find("body_rate_xy")->value, 1e-12);
  for (const char* rotor : {"rotor_1_speed_max", "rotor_2_speed_min", "rotor_4_speed_max"})
    EXPECT_NEAR(report.find(rotor)->value, model.hover_rotor_speed(), 1e-9 * model.hover_rotor_speed());
}

// Rest to rest in one segment: x = x₀ + Δ(35u⁴ − 84u⁵ + 70u⁶ − 20u⁷), so the peak speed is
// (35·4/16 − 84·5/32 + 70·6/64 − 20·7/128) Δ/T = 2.1875 Δ/T at t = T/2, and the peak
// acceleration is at u = ½ ± √(…): compared with a 10⁶-point scan of ‖r̈‖.
TEST(Feasibility, CertifiedPeaksMatchClosedFormAndDenseScan) {
  const double T = 1.3, delta = 2.0;
  const Plan plan = plan_of(scenarios::with_rest_ends({point(0, 0, 0, 1), point(T, delta, 0, 1)}));
  const VehiclePlan& vehicle = plan.vehicles[0];
  const FeasibilityReport& report = *vehicle.feasibility;
  const Peak& speed = *report.find("speed");
  EXPECT_NEAR(speed.value, 2.1875 * delta / T, 1e-9 * speed.value);
  EXPECT_NEAR(speed.time, T / 2, 1e-4);  // a flat maximum: time to √tolerance
  EXPECT_TRUE(speed.certified);
  EXPECT_LE(speed.bound - speed.value, 1e-9 * speed.value);
  double dense = 0.0;
  for (int i = 0; i <= 1000000; ++i)
    dense = std::max(dense, std::abs(vehicle.axis(Axis::kX).evaluate(T * i / 1e6, 2)));
  const Peak& acceleration = *report.find("acceleration");
  EXPECT_GE(acceleration.bound, dense);
  EXPECT_NEAR(acceleration.value, dense, 1e-9 * dense);
}

// The flatness-map peaks of a plan by a dense scan of n + 1 times.
struct DenseFlatPeaks {
  double tilt = 0, rate = 0, yaw_rate = 0, rotor_max = -INFINITY, rotor_min = INFINITY;
};
DenseFlatPeaks dense_flat_peaks(const VehiclePlan& vehicle, const FlatnessMap& map, int n) {
  DenseFlatPeaks peaks;
  FlatState previous;
  for (int i = 0; i <= n; ++i) {
    const double t = vehicle.start_time() + (vehicle.end_time() - vehicle.start_time()) * i / n;
    const FlatState s = map(flat_outputs(vehicle, t), i ? &previous : nullptr);
    peaks.tilt = std::max(peaks.tilt, s.tilt());
    peaks.rate = std::max(peaks.rate, s.body_rate.head<2>().norm());
    peaks.yaw_rate = std::max(peaks.yaw_rate, std::abs(s.body_rate.z()));
    peaks.rotor_max = std::max(peaks.rotor_max, s.signed_rotor_speed(2));
    peaks.rotor_min = std::min(peaks.rotor_min, s.signed_rotor_speed(2));
    previous = s;
  }
  return peaks;
}

// The report's sampled peaks against a dense scan: each bound is beyond the scan; on a fine
// scan (`attained`: some 10⁵ points per segment) each value is attained, no more than 1e-6
// beyond the scan's (which may miss the report's point by a little where a rotor speed turns
// sharply); and — when the report was refined to a reporting tolerance
// (FeasibilityOptions::sampled_tolerance) — each value is within it of the scan's.
void expect_sampled_peaks_bracket(const FeasibilityReport& report, const DenseFlatPeaks& dense,
                                  const std::string& label, bool attained,
                                  std::optional<double> tolerance = std::nullopt) {
  const std::pair<const char*, double> maxima[] = {{"tilt", dense.tilt},
                                                   {"body_rate_xy", dense.rate},
                                                   {"yaw_rate", dense.yaw_rate},
                                                   {"rotor_3_speed_max", dense.rotor_max}};
  for (const auto& [name, value] : maxima) {
    const Peak& peak = *report.find(name);
    if (attained) {
      EXPECT_LE(peak.value, value + 1e-6 * std::abs(value) + 1e-12) << name << " " << label;
    }
    if (tolerance) {
      EXPECT_GE(peak.value, value * (1 - *tolerance)) << name << " " << label;
    }
    EXPECT_GE(peak.bound, value) << name << " " << label;
    EXPECT_FALSE(peak.certified);
  }
  const Peak& low = *report.find("rotor_3_speed_min");
  if (attained) {
    EXPECT_GE(low.value, dense.rotor_min - 1e-6 * std::abs(dense.rotor_min) - 1e-12) << label;
  }
  if (tolerance) {
    EXPECT_LE(low.value, dense.rotor_min + *tolerance * std::abs(dense.rotor_min)) << label;
  }
  EXPECT_LE(low.bound, dense.rotor_min) << label;
}

// The sampled flatness-map peaks against a 2·10⁵-point scan of random plans.
TEST(Feasibility, SampledPeaksMatchADenseScan) {
  const VehicleModel model = vehicle_model("hummingbird");
  const FlatnessMap map(model);
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const Plan plan = plan_of(random_problem(seed, 3));
    const DenseFlatPeaks dense = dense_flat_peaks(plan.vehicles[0], map, 200000);
    const std::string label = "seed " + std::to_string(seed);
    expect_sampled_peaks_bracket(*plan.vehicles[0].feasibility, dense, label, true);
    expect_sampled_peaks_bracket(analyze_feasibility(plan.vehicles[0], model, {.sampled_tolerance = 1e-4}),
                                 dense, label + ", refined", true, 1e-4);
  }
}

// The report evaluates a segment's grid from tables of its basis's derivatives at the grid's
// times, kept per basis for the last few asked for. Plans of other bases — x, y, z and ψ each
// with their own minimised derivative, snap and jerk, 8 to 15 coefficients: 14 tables, more
// than are kept — match a dense scan (made through the plan's own evaluation, not the
// tables); and the first plan's report, its tables made again after the others pushed them
// out, is the same to the bit.
TEST(Feasibility, EveryBasisMatchesADenseScanAndTablesMadeAgainGiveTheSameReport) {
  const VehicleModel model = vehicle_model("hummingbird");
  const FlatnessMap map(model);
  const Basis bases[] = {{8, 4, 2}, {9, 4, 3}, {10, 3, 2}, {11, 4, 2}, {12, 4, 1}, {14, 4, 2}, {15, 4, 3}};
  std::vector<FeasibilityReport> reports;
  for (const Basis& basis : bases) {
    Problem problem = random_problem(5, 3);
    problem.basis = basis;
    const Plan plan = plan_of(problem);
    ASSERT_TRUE(plan.ok());
    const std::string label = "n = " + std::to_string(basis.coefficients) +
                              ", k = " + std::to_string(basis.minimize_derivative) +
                              ", yaw k = " + std::to_string(basis.yaw_minimize_derivative);
    expect_sampled_peaks_bracket(*plan.vehicles[0].feasibility,
                                 dense_flat_peaks(plan.vehicles[0], map, 60000), label, true);
    reports.push_back(*plan.vehicles[0].feasibility);
  }
  Problem first = random_problem(5, 3);
  first.basis = bases[0];
  const FeasibilityReport again = *plan_of(first).vehicles[0].feasibility;
  ASSERT_EQ(again.peaks.size(), reports[0].peaks.size());
  EXPECT_EQ(again.samples, reports[0].samples);
  for (size_t i = 0; i < again.peaks.size(); ++i) {
    EXPECT_EQ(again.peaks[i].value, reports[0].peaks[i].value) << again.peaks[i].quantity;
    EXPECT_EQ(again.peaks[i].bound, reports[0].peaks[i].bound) << again.peaks[i].quantity;
  }
}

// A grid finer than the report keeps tables for (257 intervals and more) is built for the
// report alone: its peaks still match a dense scan.
TEST(Feasibility, AFineGridMatchesADenseScan) {
  const VehicleModel model = vehicle_model("hummingbird");
  const Plan plan = plan_of(random_problem(2, 3));
  const FeasibilityReport fine = analyze_feasibility(
      plan.vehicles[0], model, {.grid_intervals = 301, .sampled_tolerance = std::nullopt});
  EXPECT_GE(fine.samples, 3 * 302);
  expect_sampled_peaks_bracket(fine, dense_flat_peaks(plan.vehicles[0], FlatnessMap(model), 200000),
                               "301 intervals", true);
}

// A plan of 2100 segments has 35 700 grid states (17 per segment), more than the report keeps
// between its passes (4096): the grids its refinement needs are computed again from each
// segment's seed state. The peaks still bracket a 2·10⁵-point scan (95 points a segment: too
// coarse to hold the report's values to it).
TEST(Feasibility, ManySegmentsAreStreamedAndStillMatchADenseScan) {
  const VehicleModel model = vehicle_model("hummingbird");
  const FlatnessMap map(model);
  const Plan plan = plan_of(random_problem(9, 2100));
  ASSERT_GT(plan.vehicles[0].feasibility->samples, 4096);
  expect_sampled_peaks_bracket(*plan.vehicles[0].feasibility, dense_flat_peaks(plan.vehicles[0], map, 200000),
                               "2100 segments", false);
}

// From kParallelSegments on, the first pass runs on two threads, the second half seeded by
// the attitudes chained over the first (SampledPeaks::start_at): the report is the one
// thread's to the bit — every peak's value, bound, time, segment and verdict, and the
// counts. On the 2100 calm segments above, and on 2100 segments between random points ±10 m
// apart, 1 s apart, which tilt past 90° (checked): there the attitude's continuous choice
// has flipped before the middle, so a seed taken from the second half's own outputs, without
// the chain, is wrong (measured with such a seed: the check that guards it failed, the second
// half was walked again, and this test still passed — so that path gives the same report).
TEST(Feasibility, TheTwoThreadFirstPassGivesTheOneThreadReportToTheBit) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> far(-10.0, 10.0);
  std::vector<Keyframe> keyframes;
  for (int i = 0; i <= 2100; ++i) {
    const double x = far(rng), y = far(rng), z = far(rng);
    keyframes.push_back(point(1.0 * i, x, y, z));
  }
  const VehicleModel model = vehicle_model("hummingbird");
  const Problem problems[] = {random_problem(9, 2100), scenarios::with_rest_ends(keyframes)};
  for (const Problem& problem : problems) {
    const Plan plan = plan_keyframes(problem, {.feasibility = false});
    ASSERT_TRUE(plan.ok()) << plan.report();
    const VehiclePlan& vehicle = plan.vehicles[0];
    ASSERT_GE(vehicle.axes[0].segment_count(), kParallelSegments);
    // With 2 grid intervals the report keeps the grids of the first 1365 segments, some of
    // them in the second half.
    for (const int intervals : {16, 2}) {
      const FeasibilityReport two = analyze_feasibility(
          vehicle, model, {.grid_intervals = intervals, .sampled_tolerance = std::nullopt});
      const FeasibilityReport one = analyze_feasibility(
          vehicle, model,
          {.grid_intervals = intervals, .sampled_tolerance = std::nullopt, .parallel = false});
      EXPECT_EQ(two.samples, one.samples);
      EXPECT_EQ(two.free_fall_samples, one.free_fall_samples);
      EXPECT_EQ(two.yaw_singular_samples, one.yaw_singular_samples);
      EXPECT_EQ(two.verdict, one.verdict);
      ASSERT_EQ(two.peaks.size(), one.peaks.size());
      for (size_t i = 0; i < one.peaks.size(); ++i) {
        const Peak &a = two.peaks[i], &b = one.peaks[i];
        EXPECT_EQ(a.quantity, b.quantity);
        EXPECT_EQ(a.value, b.value) << b.quantity;
        EXPECT_EQ(a.bound, b.bound) << b.quantity;
        EXPECT_EQ(a.time, b.time) << b.quantity;
        EXPECT_EQ(a.segment, b.segment) << b.quantity;
        EXPECT_EQ(a.verdict, b.verdict) << b.quantity;
      }
      if (&problem == &problems[1]) {
        const auto tilt = std::find_if(one.peaks.begin(), one.peaks.end(),
                                       [](const Peak& peak) { return peak.quantity == "tilt"; });
        ASSERT_NE(tilt, one.peaks.end());
        EXPECT_GT(tilt->value, 0.5 * std::numbers::pi);
      }
    }
  }
}

// Tolerances outside (0, 1) are refused, naming the field, instead of refining to the
// evaluation limit (non-positive) or not at all (NaN).
TEST(Feasibility, BadTolerancesAreRefusedByName) {
  const VehicleModel model = vehicle_model("hummingbird");
  const VehiclePlan vehicle = plan_of(random_problem(1, 3)).vehicles[0];
  for (double bad : {0.0, -1e-3, 1.0, std::nan("")}) {
    try {
      analyze_feasibility(vehicle, model, {.sampled_tolerance = bad});
      ADD_FAILURE() << "sampled_tolerance " << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("sampled_tolerance"), std::string::npos) << e.what();
    }
    FeasibilityOptions loose;
    loose.relative_tolerance = bad;
    try {
      analyze_feasibility(vehicle, model, loose);
      ADD_FAILURE() << "relative_tolerance " << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("relative_tolerance"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(analyze_feasibility(vehicle, model, {.sampled_tolerance = 1e-3}));
}

// The report's work does not grow with the flight's duration (a denial-of-service lever and,
// past ~4·10⁶ s, an overflow before): the same plan slowed 10³× and 10⁶× is sampled on as many
// points (within the refinement's variation, 2×) as at its own times, and its peaks still
// match a 2·10⁵-point scan — a segment's shape in normalised time does not change with its
// duration. (Slowed 10⁶×, the rates are ~1e-12: only the ratio tests are meaningful there.)
TEST(Feasibility, ALongFlightCostsNoMoreThanAShortOne) {
  const VehicleModel model = vehicle_model("hummingbird");
  const FlatnessMap map(model);
  const Plan plan = plan_of(random_problem(2, 3));
  const int samples = plan.vehicles[0].feasibility->samples;
  for (double alpha : {1e3, 1e6}) {
    const VehiclePlan slow = time_scaled(plan.vehicles[0], alpha);
    const FeasibilityReport report = analyze_feasibility(slow, model);
    EXPECT_LE(report.samples, 2 * samples) << alpha;
    if (alpha == 1e3)
      expect_sampled_peaks_bracket(report, dense_flat_peaks(slow, map, 200000), "slowed 1e3", true);
  }
}

// The rotor command Ω + Ω̇/k_m the motors need (flight_simulator.h) on random plans fitted to
// the limits (so every rotor speed is real: where ω² crosses zero, ±√|ω²| has no derivative).
// Ω̇ here by central differences over ±1 µs at 20 001 times; the report's by five-point
// differences on its grid and central ones at its refinement, an estimate: within 0.5 % of
// the dense peaks.
TEST(Feasibility, RotorCommandsMatchADenseScan) {
  const VehicleModel model = vehicle_model("hummingbird");
  const FlatnessMap map(model);
  for (unsigned seed = 1; seed <= 4; ++seed) {
    VehiclePlan vehicle = plan_of(random_problem(seed, 3)).vehicles[0];
    fit_to_limits(vehicle, model);
    const FeasibilityReport report = analyze_feasibility(vehicle, model, {.sampled_tolerance = 1e-3});
    EXPECT_EQ(report.verdict, vehicle.feasibility->verdict) << seed;  // refinement decides nothing new
    double command_max = -INFINITY, command_min = INFINITY;
    auto speed = [&](double t) { return map(flat_outputs(vehicle, t)).signed_rotor_speed(2); };
    for (int i = 0; i <= 20000; ++i) {
      const double t = std::min(
          vehicle.start_time() + (vehicle.end_time() - vehicle.start_time()) * i / 20000, vehicle.end_time());
      const double a = std::max(t - 1e-6, vehicle.start_time()), b = std::min(t + 1e-6, vehicle.end_time());
      const double command = speed(t) + (speed(b) - speed(a)) / (b - a) / model.motor_gain;
      command_max = std::max(command_max, command), command_min = std::min(command_min, command);
    }
    EXPECT_NEAR(report.find("rotor_3_command_max")->value, command_max, 5e-3 * command_max) << seed;
    EXPECT_NEAR(report.find("rotor_3_command_min")->value, command_min, 5e-3 * command_min) << seed;
    EXPECT_GE(report.find("rotor_3_command_min")->value, model.min_rotor_speed * (1 - 1e-9)) << seed;
  }
}

// 1 m up in 0.35 s from rest to rest needs more than the rotors' 4 k_F ω_max² (6.1 N·…):
// the report says thrust_max is infeasible, by how much, and at the time where a dense scan
// finds the largest ‖r̈ + g‖ (to 1e-4 s: the maximum is flat to second order).
TEST(Feasibility, TooMuchThrustIsNamedWithItsTime) {
  const VehicleModel model = vehicle_model("hummingbird");
  const Plan plan = plan_of(scenarios::with_rest_ends({point(0, 0, 0, 1), point(0.35, 0, 0, 2)}));
  const VehiclePlan& vehicle = plan.vehicles[0];
  const FeasibilityReport& report = *vehicle.feasibility;
  EXPECT_EQ(report.verdict, Verdict::kInfeasible);
  const Peak& thrust = *report.find("thrust_max");
  EXPECT_EQ(thrust.verdict, Verdict::kInfeasible);
  EXPECT_DOUBLE_EQ(*thrust.limit, 4 * model.max_rotor_thrust());
  EXPECT_GT(thrust.excess(), 0.0);
  double dense = 0, at = 0;
  for (int i = 0; i <= 100000; ++i) {
    const double t = 0.35 * i / 1e5, a = vehicle.axis(Axis::kZ).evaluate(t, 2) + kGravity;
    if (std::abs(a) > dense) dense = std::abs(a), at = t;
  }
  EXPECT_NEAR(thrust.value, model.mass * dense, 1e-8 * thrust.value);
  EXPECT_NEAR(thrust.time, at, 1e-4);
  EXPECT_EQ(thrust.segment, 0);
  // Straight up: the rotors share the thrust, each past its maximum speed.
  EXPECT_EQ(report.find("rotor_1_speed_max")->verdict, Verdict::kInfeasible);
  // And braking harder than g turns it upside down (tilt π), which the report names too.
  EXPECT_NEAR(report.find("tilt")->value, M_PI, 1e-9);
}

// Slowing a plan by α (§7.2.5) lowers the thrust and body-rate peaks monotonically, towards
// m g and 0.
TEST(Feasibility, SlowerPlansHaveLowerPeaks) {
  const VehicleModel model = vehicle_model("hummingbird");
  const Plan plan = plan_of(random_problem(5, 4));
  double thrust = INFINITY, rate = INFINITY;
  for (double alpha : {0.5, 1.0, 1.5, 3.0, 10.0, 40.0}) {
    const FeasibilityReport report = analyze_feasibility(time_scaled(plan.vehicles[0], alpha), model);
    EXPECT_LT(report.find("thrust_max")->value, thrust) << alpha;
    EXPECT_LT(report.find("body_rate_xy")->value, rate) << alpha;
    thrust = report.find("thrust_max")->value;
    rate = report.find("body_rate_xy")->value;
  }
  EXPECT_NEAR(thrust, model.mass * kGravity, 1e-3 * model.mass * kGravity);
  EXPECT_LT(rate, 1e-3);
}

// The minimal time scale makes the worst limit exactly active: at α* that limit's peak is
// within 1e-4 (relative) of it and the report is feasible; just below α* it is not.
TEST(Feasibility, MinimalTimeScaleMakesTheWorstLimitActive) {
  const VehicleModel model = vehicle_model("hummingbird");
  for (const Problem& problem :
       {scenarios::with_rest_ends({point(0, 0, 0, 1), point(0.35, 0, 0, 2)}), random_problem(2, 3),
        scenarios::with_rest_ends({point(0, 0, 0, 1), point(3, 0.5, 0, 1)})}) {
    const Plan plan = plan_of(problem);
    const auto alpha = minimum_time_scale(plan.vehicles[0], model);
    ASSERT_TRUE(alpha.has_value());
    const FeasibilityReport at = analyze_feasibility(time_scaled(plan.vehicles[0], *alpha), model);
    EXPECT_EQ(at.verdict, Verdict::kFeasible);
    const Peak& worst = *at.worst();
    EXPECT_LT(std::abs(worst.excess()) / *worst.limit, 1e-4) << worst.quantity << " at alpha " << *alpha;
    EXPECT_NE(analyze_feasibility(time_scaled(plan.vehicles[0], *alpha * (1 - 1e-5)), model).verdict,
              Verdict::kFeasible);
  }
}

// §6.3.3: a stop that must end at 2 m/s exceeds a 3 m/s² threshold; freed, the final
// velocity lowers the peaks under it and the fallback is used. With a threshold nothing
// meets, the plan is unsafe and carries both checks.
TEST(Feasibility, SafetyFallbackFreesTheFinalVelocity) {
  Problem problem = scenarios::with_rest_ends({point(0, 0, 0, 1), point(2, 2, 0, 1)});
  problem.vehicles[0].keyframes.back().fixed[0][1] = 4.0;
  problem.vehicles[0].safety.acceleration = 3.0;
  const Plan safe = plan_keyframes(problem);
  ASSERT_TRUE(safe.ok()) << safe.report();
  const SafetyReport& report = *safe.vehicles[0].safety;
  EXPECT_FALSE(report.planned.safe());
  ASSERT_TRUE(report.fallback.has_value());
  EXPECT_TRUE(report.fallback->safe());
  EXPECT_TRUE(report.fallback_used);
  EXPECT_LT(safe.vehicles[0].axis(Axis::kX).evaluate(2.0, 1), 4.0);
  EXPECT_LE(certified_axis_peak(safe.vehicles[0], Axis::kX, 2), 3.0);

  problem.vehicles[0].safety.acceleration = 0.1;
  const Plan unsafe = plan_keyframes(problem);
  EXPECT_EQ(unsafe.status, PlanStatus::kUnsafe);
  ASSERT_EQ(unsafe.vehicles.size(), 1u);
  EXPECT_FALSE(unsafe.vehicles[0].safety->planned.safe());
  EXPECT_FALSE(unsafe.vehicles[0].safety->fallback->safe());
  EXPECT_FALSE(unsafe.vehicles[0].safety->fallback_used);

  problem.vehicles[0].safety.jerk = -1.0;
  const Plan invalid = plan_keyframes(problem);
  ASSERT_EQ(invalid.status, PlanStatus::kInvalid);
  EXPECT_EQ(invalid.errors[0].path, "vehicles[0].safety.jerk");
}

}  // namespace
}  // namespace snapplan::planner
