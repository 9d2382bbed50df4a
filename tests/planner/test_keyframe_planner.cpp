// The keyframe planner (thesis §6.2.1) against closed forms, an independent dense
// formulation, numerical integrals and the exact time-scaling law.
#include "reference_min_snap.h"
#include "snapplan/planner/analysis/feasibility.h"
#include "snapplan/planner/analysis/flight_simulator.h"
#include "snapplan/planner/analysis/plan_scaling.h"
#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/problem_builder.h"
#include "snapplan/planner/model/yaw.h"
#include "snapplan/planner/polynomial/polynomial_scaling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace snapplan::planner {
namespace {

constexpr int kX = 0, kY = 1, kZ = 2, kYaw = 3;

Keyframe keyframe(double t, std::optional<double> x, std::optional<double> y, std::optional<double> z,
                  std::optional<double> yaw = std::nullopt) {
  Keyframe k;
  k.time = t;
  k.fixed[kX][0] = x;
  k.fixed[kY][0] = y;
  k.fixed[kZ][0] = z;
  k.fixed[kYaw][0] = yaw;
  return k;
}

// Rest at the ends as a file means it: derivatives 1..k−1 of position and 1..k_ψ−1 of yaw.
void rest(Keyframe& k, const Basis& basis) {
  for (int axis = 0; axis < 3; ++axis)
    for (int order = 1; order < basis.minimize_derivative; ++order) k.fixed[axis][order] = 0.0;
  for (int order = 1; order < basis.yaw_minimize_derivative; ++order) k.fixed[kYaw][order] = 0.0;
}

Problem single_vehicle(std::vector<Keyframe> keyframes, Basis basis = {}) {
  rest(keyframes.front(), basis);
  rest(keyframes.back(), basis);
  Problem problem;
  problem.basis = basis;
  Vehicle vehicle;
  vehicle.id = "quad";
  vehicle.keyframes = std::move(keyframes);
  problem.vehicles.push_back(std::move(vehicle));
  return problem;
}

// ∫_0^1 (h'''')² du for h = 35u⁴ − 84u⁵ + 70u⁶ − 20u⁷, computed in exact rationals.
constexpr double kRestToRestSnapIntegral = 100800.0;

// One rest-to-rest segment is the degree-7 polynomial x₀ + Δ h(t/T) whatever n_p, with
// cost Δ² · 100800 / T⁷ per axis (yaw: the cubic 3u² − 2u³, cost 12 Δ²/T³).
// Tolerances: values relative 1e-10 of their scale, costs relative 1e-10.
TEST(MinSnap, SingleSegmentEqualsClosedForm) {
  for (int n = 8; n <= kMaxCoefficients; ++n) {
    Basis basis;
    basis.coefficients = n;
    const double T = 2.5;
    const Eigen::Vector3d start(0.5, -1.0, 2.0), delta(3.0, 1.5, -0.7);
    const double yaw_delta = 1.2;
    const Problem problem = single_vehicle(
        {keyframe(0.0, start.x(), start.y(), start.z(), 0.0),
         keyframe(T, start.x() + delta.x(), start.y() + delta.y(), start.z() + delta.z(), yaw_delta)},
        basis);
    const Plan plan = plan_keyframes(problem);
    ASSERT_TRUE(plan.ok()) << plan.report();
    const VehiclePlan& vehicle = plan.vehicles[0];
    for (double u : {0.0, 0.13, 0.5, 0.77, 1.0}) {
      const double h = 35 * std::pow(u, 4) - 84 * std::pow(u, 5) + 70 * std::pow(u, 6) - 20 * std::pow(u, 7);
      const double h1 =
          140 * std::pow(u, 3) - 420 * std::pow(u, 4) + 420 * std::pow(u, 5) - 140 * std::pow(u, 6);
      const double h4 = 840 - 10080 * u + 25200 * u * u - 16800 * u * u * u;
      for (int axis = 0; axis < 3; ++axis) {
        const PiecewisePolynomial& x = vehicle.axes[axis];
        EXPECT_NEAR(x.evaluate(u * T, 0), start[axis] + delta[axis] * h, 1e-10 * 3) << n;
        EXPECT_NEAR(x.evaluate(u * T, 1), delta[axis] * h1 / T, 1e-10 * 3) << n;
        EXPECT_NEAR(x.evaluate(u * T, 4), delta[axis] * h4 / std::pow(T, 4), 1e-9 * 3) << n;
      }
      EXPECT_NEAR(vehicle.axis(Axis::kYaw).evaluate(u * T), yaw_delta * (3 * u * u - 2 * u * u * u), 1e-12);
    }
    const double expected = delta.squaredNorm() * kRestToRestSnapIntegral / std::pow(T, 7);
    EXPECT_NEAR(plan.cost, expected, 1e-10 * expected) << n;
    EXPECT_NEAR(plan.yaw_cost, 12.0 * yaw_delta * yaw_delta / std::pow(T, 3), 1e-12) << n;
  }
}

Problem five_keyframes(int n) {
  Basis basis;
  basis.coefficients = n;
  std::vector<Keyframe> keyframes = {keyframe(0.0, 0, 0, 1, 0), keyframe(1.2, 1, 2, 1.5),
                                     keyframe(2.0, 2, 1, 1, 0.5), keyframe(3.5, 0, -1, 2),
                                     keyframe(5.0, -1, 0, 1, 0.2)};
  keyframes[2].fixed[kX][1] = 0.5;  // a fixed velocity component in the middle
  return single_vehicle(keyframes, basis);
}

// With n_p ≥ 2k the unconstrained optimum is piecewise degree 2k−1 (Euler–Lagrange), so it
// cannot depend on n_p: same cost to 1e-9 relative, a direct check of the basis.
TEST(MinSnap, OptimumDoesNotDependOnCoefficientCount) {
  const Plan reference = plan_keyframes(five_keyframes(8));
  ASSERT_TRUE(reference.ok()) << reference.report();
  for (int n = 9; n <= kMaxCoefficients; ++n) {
    const Plan plan = plan_keyframes(five_keyframes(n));
    ASSERT_TRUE(plan.ok()) << plan.report();
    EXPECT_NEAR(plan.cost, reference.cost, 1e-9 * reference.cost) << n;
    EXPECT_NEAR(plan.yaw_cost, reference.yaw_cost, 1e-9 * reference.yaw_cost) << n;
  }
}

// Invariants of a solved plan: keyframes hit, derivatives 0..k continuous at interior
// keyframes, fixed derivatives held (absolute 1e-9 on values of order 1–100), and the
// reported cost equal to composite Simpson integration of the sampled snap (2000
// intervals per segment: error ~1e-12 relative for these polynomials; tolerance 1e-8).
TEST(MinSnap, KeyframesContinuityFixedValuesAndCostIntegral) {
  const Problem problem = five_keyframes(10);
  const Plan plan = plan_keyframes(problem);
  ASSERT_TRUE(plan.ok()) << plan.report();
  const VehiclePlan& vehicle = plan.vehicles[0];
  const auto& keyframes = problem.vehicles[0].keyframes;
  for (size_t i = 0; i < keyframes.size(); ++i)
    for (int axis = 0; axis < kAxisCount; ++axis) {
      const PiecewisePolynomial& x = vehicle.axes[axis];
      const int k = problem.basis.minimized_derivative(axis);
      for (int order = 0; order <= kMaxFixedOrder; ++order) {
        const double scale = std::pow(10.0, order);
        const int left = static_cast<int>(i) - 1, right = static_cast<int>(i);
        const auto& fixed = keyframes[i].fixed[axis][order];
        if (left >= 0 && fixed) {
          EXPECT_NEAR(x.evaluate_segment(left, x.duration(left), order), *fixed, 1e-9 * scale);
        }
        if (right < x.segment_count() && fixed) {
          EXPECT_NEAR(x.evaluate_segment(right, 0.0, order), *fixed, 1e-9 * scale);
        }
        if (left >= 0 && right < x.segment_count() && order <= k) {
          EXPECT_NEAR(x.evaluate_segment(left, x.duration(left), order),
                      x.evaluate_segment(right, 0.0, order), 1e-9 * scale)
              << "axis " << axis << " order " << order << " keyframe " << i;
        }
      }
    }
  double simpson = 0.0;
  const int intervals = 2000;
  for (int axis = 0; axis < 3; ++axis) {
    const PiecewisePolynomial& x = vehicle.axes[axis];
    for (int w = 0; w < x.segment_count(); ++w) {
      const double h = x.duration(w) / intervals;
      for (int j = 0; j <= intervals; ++j) {
        const double snap = x.evaluate_segment(w, j * h, 4);
        const double weight = (j == 0 || j == intervals) ? 1.0 : (j % 2 == 1 ? 4.0 : 2.0);
        simpson += weight * snap * snap * h / 3.0;
      }
    }
  }
  EXPECT_NEAR(plan.cost, simpson, 1e-8 * simpson);
  EXPECT_NEAR(vehicle.axis(Axis::kYaw).cost(), vehicle.axis(Axis::kYaw).integral_of_squared_derivative(2),
              1e-12 * (1.0 + vehicle.yaw_cost));
}

// 50 seeded random problems of 1–30 segments against the dense long-double power-basis
// formulation: cost to 1e-8 relative, and positions mid-segment to 1e-8 relative.
TEST(MinSnap, MatchesIndependentDenseFormulation) {
  std::mt19937 rng(2012);
  std::uniform_int_distribution<int> segments(1, 30), coefficients(8, 12);
  std::uniform_real_distribution<double> duration(0.3, 3.0), position(-5.0, 5.0), unit(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int m = segments(rng);
    Basis basis;
    basis.coefficients = coefficients(rng);
    std::vector<Keyframe> keyframes;
    double t = position(rng);
    for (int i = 0; i <= m; ++i) {
      keyframes.push_back(keyframe(t, position(rng), position(rng), position(rng),
                                   unit(rng) < 0.5 ? std::optional<double>(position(rng)) : std::nullopt));
      if (i > 0 && i < m && unit(rng) < 0.2) keyframes.back().fixed[kY][1] = position(rng);  // velocity
      if (i > 0 && i < m && unit(rng) < 0.1) keyframes.back().fixed[kZ][3] = position(rng);  // jerk
      t += duration(rng);
    }
    keyframes.front().fixed[kYaw][0] = 0.0;
    keyframes.back().fixed[kYaw][0] = 1.0;
    Problem problem = single_vehicle(keyframes, basis);
    if (unit(rng) < 0.3) problem.vehicles[0].keyframes.back().fixed[kX][2] = std::nullopt;  // free end
    problem.yaw_wrap = false;  // the reference takes the random yaws as given (yaw.h)
    const Plan plan = plan_keyframes(problem);
    ASSERT_TRUE(plan.ok()) << "trial " << trial << ": " << plan.report();
    std::vector<double> times;
    for (const Keyframe& k : problem.vehicles[0].keyframes) times.push_back(k.time);
    double reference_cost = 0.0;
    for (int axis = 0; axis < kAxisCount; ++axis) {
      std::vector<FixedValues> fixed;
      for (const Keyframe& k : problem.vehicles[0].keyframes) fixed.push_back(k.fixed[axis]);
      const auto reference =
          testing::reference_min_snap(times, fixed, basis.coefficients, basis.minimized_derivative(axis));
      const double cost = plan.vehicles[0].axes[axis].cost();
      EXPECT_NEAR(cost, static_cast<double>(reference.cost), 1e-8 * static_cast<double>(reference.cost))
          << "trial " << trial << " axis " << axis_name(axis) << " m " << m;
      if (axis < 3) reference_cost += static_cast<double>(reference.cost);
      for (size_t w = 0; w + 1 < times.size(); ++w) {
        const double mid = 0.5 * (times[w] + times[w + 1]);
        const double expected = static_cast<double>(reference.evaluate(mid, 0));
        EXPECT_NEAR(plan.vehicles[0].axes[axis].evaluate(mid), expected, 1e-8 * (1.0 + std::abs(expected)))
            << "trial " << trial;
      }
    }
    EXPECT_NEAR(plan.cost, reference_cost, 1e-8 * reference_cost);
  }
}

// Segments whose durations differ by 20× and 150× (the segment-time optimiser visits such
// splits): the solve converges and matches the long-double reference (cost 1e-8). At 10³×
// and 10⁴× the KKT condition (∝ ratio⁷) is beyond double precision: then the plan must be
// either right (1e-6) or an honest solver_failed — never a plan that misses its keyframes.
TEST(MinSnap, VeryUnequalSegmentDurations) {
  for (double ratio : {20.0, 150.0, 1e3, 1e4}) {
    const double shortest = 4.0 / ratio;
    std::vector<Keyframe> keyframes = {keyframe(0.0, 0, 0, 1, 0), keyframe(shortest, 1, 0.2, 1),
                                       keyframe(2 * shortest, 1.5, 1.5, 1.2),
                                       keyframe(2 * shortest + 4.0, 3, 1, 1, 0)};
    const Problem problem = single_vehicle(keyframes);
    const Plan plan = plan_keyframes(problem);
    if (ratio > 200.0 && !plan.ok()) {
      EXPECT_EQ(plan.status, PlanStatus::kSolverFailed) << plan.report();
      EXPECT_TRUE(plan.vehicles.empty());
      continue;
    }
    ASSERT_TRUE(plan.ok()) << "ratio " << ratio << ": " << plan.report();
    std::vector<double> times;
    for (const Keyframe& k : problem.vehicles[0].keyframes) times.push_back(k.time);
    double reference = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<FixedValues> fixed;
      for (const Keyframe& k : problem.vehicles[0].keyframes) fixed.push_back(k.fixed[axis]);
      reference += static_cast<double>(testing::reference_min_snap(times, fixed, 10, 4).cost);
    }
    EXPECT_NEAR(plan.cost, reference, (ratio > 200.0 ? 1e-6 : 1e-8) * reference) << "ratio " << ratio;
  }
}

// Times multiplied by α: the path is the same, x_α(α t) = x(t), and the cost scales by
// exactly α^{1−2k} = α⁻⁷ (6.5), yaw by α⁻³. Tolerance 1e-9 relative.
TEST(MinSnap, TimeScalingIsExact) {
  const Problem base = five_keyframes(10);
  const Plan plan = plan_keyframes(base);
  ASSERT_TRUE(plan.ok());
  for (double alpha : {0.1, 0.5, 3.0, 40.0}) {
    Problem scaled = base;
    for (Keyframe& k : scaled.vehicles[0].keyframes) {
      k.time *= alpha;
      for (int axis = 0; axis < kAxisCount; ++axis)  // fixed derivatives scale as α⁻ʲ
        for (int order = 1; order <= kMaxFixedOrder; ++order)
          if (k.fixed[axis][order]) *k.fixed[axis][order] *= std::pow(alpha, -order);
    }
    const Plan scaled_plan = plan_keyframes(scaled);
    ASSERT_TRUE(scaled_plan.ok());
    EXPECT_NEAR(scaled_plan.cost, plan.cost * std::pow(alpha, -7), 1e-9 * plan.cost * std::pow(alpha, -7));
    EXPECT_NEAR(scaled_plan.yaw_cost, plan.yaw_cost * std::pow(alpha, -3),
                1e-9 * plan.yaw_cost * std::pow(alpha, -3));
    for (double t = 0.0; t <= 5.0; t += 0.37)
      for (int axis = 0; axis < kAxisCount; ++axis)
        EXPECT_NEAR(scaled_plan.vehicles[0].axes[axis].evaluate(alpha * t),
                    plan.vehicles[0].axes[axis].evaluate(t), 1e-9 * 3.0);
  }
}

// The exact map of a plan (scaling.h) equals re-solving the scaled problem: time by α
// (coefficients to 1e-9 relative of their size) and space by a shift and scale per axis.
TEST(MinSnap, ScalingAPlanEqualsResolving) {
  const Problem base = five_keyframes(10);
  const Plan plan = plan_keyframes(base);
  ASSERT_TRUE(plan.ok());
  for (double alpha : {0.25, 2.0, 7.0}) {
    Problem scaled = base;
    for (Keyframe& k : scaled.vehicles[0].keyframes) {
      k.time = base.vehicles[0].keyframes[0].time + alpha * (k.time - base.vehicles[0].keyframes[0].time);
      for (int axis = 0; axis < kAxisCount; ++axis)
        for (int order = 1; order <= kMaxFixedOrder; ++order)
          if (k.fixed[axis][order]) *k.fixed[axis][order] *= std::pow(alpha, -order);
    }
    const Plan resolved = plan_keyframes(scaled);
    const Plan mapped = time_scaled(plan, alpha);
    ASSERT_TRUE(resolved.ok());
    EXPECT_NEAR(mapped.cost, resolved.cost, 1e-9 * resolved.cost);
    for (int axis = 0; axis < kAxisCount; ++axis)
      for (int w = 0; w < 4; ++w) {
        const Eigen::VectorXd& a = mapped.vehicles[0].axes[axis].coefficients(w);
        const Eigen::VectorXd& b = resolved.vehicles[0].axes[axis].coefficients(w);
        EXPECT_LT((a - b).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + b.lpNorm<Eigen::Infinity>())) << alpha;
      }
  }
  // Space: x → 3 − 2x maps fixed values the same way (derivatives by −2).
  Problem mirrored = base;
  for (Keyframe& k : mirrored.vehicles[0].keyframes)
    for (int order = 0; order <= kMaxFixedOrder; ++order)
      if (k.fixed[kX][order]) *k.fixed[kX][order] = (order == 0 ? 3.0 : 0.0) - 2.0 * *k.fixed[kX][order];
  const Plan resolved = plan_keyframes(mirrored);
  const PiecewisePolynomial mapped = space_mapped(plan.vehicles[0].axis(Axis::kX), -2.0, 3.0);
  for (int w = 0; w < 4; ++w)
    EXPECT_LT((mapped.coefficients(w) - resolved.vehicles[0].axis(Axis::kX).coefficients(w))
                  .lpNorm<Eigen::Infinity>(),
              1e-9 * (1.0 + mapped.coefficients(w).lpNorm<Eigen::Infinity>()));
  EXPECT_NEAR(mapped.cost(), 4.0 * plan.vehicles[0].axis(Axis::kX).cost(), 1e-12 * mapped.cost());
  EXPECT_THROW(time_scaled(plan, 0.0), std::invalid_argument);
}

// Fixed terminal time (§6.2.2, the thrown-hoop manoeuvre of §6.3.2: 1.6 m forward and 0.6 m
// down in 0.9 s from rest, final derivatives free). Later goals, starts and durations reduce
// to the same nondimensional problem and are mapped, not solved (spatial scaling); the
// result equals a fresh solve to 1e-9. A start that is not at rest does not reduce to it.
TEST(MinSnap, FixedTerminalTimeSpatialScalingFastPath) {
  auto manoeuvre = [](Eigen::Vector3d start, Eigen::Vector3d goal, double duration, double start_vx) {
    std::vector<Keyframe> keyframes = {keyframe(0.0, start.x(), start.y(), start.z(), 0.0),
                                       keyframe(duration, goal.x(), goal.y(), goal.z(), 0.0)};
    Basis basis;
    rest(keyframes.front(), basis);
    keyframes.front().fixed[kX][1] = start_vx;
    keyframes.back().fixed[kYaw][1] = 0.0;  // final velocity, acceleration, jerk free
    Problem problem;
    Vehicle vehicle;
    vehicle.id = "quad";
    vehicle.keyframes = keyframes;
    problem.vehicles.push_back(vehicle);
    return problem;
  };
  KeyframePlanner planner;
  const Plan first = planner.plan(manoeuvre({0, 0, 1.0}, {1.6, 0, 0.4}, 0.9, 0.0));
  ASSERT_TRUE(first.ok()) << first.report();
  EXPECT_EQ(first.statistics.reused_solutions, 0);
  struct Case {
    Eigen::Vector3d start, goal;
    double duration, start_vx;
    int reused;
  };
  for (const Case& c :
       {Case{{3, 2, 1}, {1, 4, 2.5}, 0.9, 0.0, 4}, Case{{-1, 0, 2}, {0.5, -3, 2}, 1.8, 0.0, 4},
        // x starts moving: x, y, z share one factorisation, so the group is solved; yaw is mapped
        Case{{0, 0, 1}, {1.6, 0, 0.4}, 0.9, 0.7, 1}}) {
    const Problem problem = manoeuvre(c.start, c.goal, c.duration, c.start_vx);
    const Plan mapped = planner.plan(problem);
    const Plan fresh = plan_keyframes(problem, {.reuse_solutions = false});
    ASSERT_TRUE(mapped.ok() && fresh.ok());
    EXPECT_EQ(mapped.statistics.reused_solutions, c.reused);
    EXPECT_NEAR(mapped.cost, fresh.cost, 1e-9 * fresh.cost);
    for (int axis = 0; axis < kAxisCount; ++axis) {
      const Eigen::VectorXd& a = mapped.vehicles[0].axes[axis].coefficients(0);
      const Eigen::VectorXd& b = fresh.vehicles[0].axes[axis].coefficients(0);
      EXPECT_LT((a - b).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + b.lpNorm<Eigen::Infinity>()));
    }
  }
}

// The kept solutions are bounded in bytes (32 MB, an entry at most 4 MB): a 2000-segment
// chain planned again is mapped from the cache (all four axes), a 25 000-segment one (about
// 4.3 MB an axis) is solved again, and keeping it did not evict the short one.
TEST(MinSnap, LongPlansAreNotKeptForReuse) {
  auto chain = [](int segments) {
    Problem problem;
    Vehicle vehicle;
    vehicle.id = "quad";
    for (int i = 0; i <= segments; ++i)
      vehicle.keyframes.push_back(
          keyframe(1.0 * i, std::sin(0.7 * i), std::cos(1.3 * i), 1.0 + 0.1 * (i % 5), 0.0));
    rest(vehicle.keyframes.front(), problem.basis);
    rest(vehicle.keyframes.back(), problem.basis);
    problem.vehicles.push_back(vehicle);
    return problem;
  };
  KeyframePlanner planner({.feasibility = false});
  const Problem short_chain = chain(2000), long_chain = chain(25000);
  for (const Problem* problem : {&short_chain, &long_chain}) {
    const Plan first = planner.plan(*problem);
    ASSERT_TRUE(first.ok()) << first.report();
    EXPECT_EQ(first.statistics.reused_solutions, 0);
  }
  EXPECT_EQ(planner.plan(long_chain).statistics.reused_solutions, 0);
  EXPECT_EQ(planner.plan(short_chain).statistics.reused_solutions, 4);
}

// Axes with different fixed patterns are solved as separate groups and still agree with
// the reference; axes with the same pattern share one factorisation.
TEST(MinSnap, SharesFactorisationAcrossAxesWithTheSamePattern) {
  const Problem same =
      single_vehicle({keyframe(0, 0, 0, 0, 0), keyframe(1, 1, 1, 1), keyframe(2, 2, 0, 1, 0)});
  const Plan plan = plan_keyframes(same);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan.statistics.factorizations, 2);                                // x, y, z together; yaw alone
  EXPECT_EQ(plan_keyframes(five_keyframes(10)).statistics.factorizations, 3);  // x differs
}

TEST(MinSnap, InvalidProblemIsReportedNotThrown) {
  Problem problem = single_vehicle({keyframe(0, 0, 0, 0, 0), keyframe(1, 1, 1, 1, 0)});
  problem.vehicles[0].keyframes[1].time = 0.0;
  const Plan plan = plan_keyframes(problem);
  EXPECT_EQ(plan.status, PlanStatus::kInvalid);
  ASSERT_FALSE(plan.errors.empty());
  EXPECT_EQ(plan.errors[0].path, "vehicles[0].keyframes[1].t");
}

}  // namespace
}  // namespace snapplan::planner

namespace snapplan::planner {
namespace {

// 2 m sideways in 0.6 s from rest to rest (examples/too_fast.json): past the Hummingbird's
// rotor speeds, thrust and body rates.
Problem too_fast() {
  ProblemBuilder builder;
  builder.vehicle("quad").keyframe(0.0, {0, 0, 1}).keyframe(0.6, {2, 0, 1});
  return builder.build();
}

TEST(Flyability, RequireFeasibleMakesAnUnflyablePlanSayWhichLimit) {
  const Plan plain = plan_keyframes(too_fast());
  ASSERT_EQ(plain.status, PlanStatus::kOptimal);  // the constraints hold; the vehicle cannot fly it
  ASSERT_EQ(plain.vehicles[0].feasibility->verdict, Verdict::kInfeasible);
  const Plan required = plan_keyframes(too_fast(), {.require_feasible = true});
  EXPECT_EQ(required.status, PlanStatus::kUnflyable);
  EXPECT_FALSE(required.ok());
  ASSERT_EQ(required.vehicles.size(), 1u);  // kept for diagnosis
  // The message names a peak that is past its limit in the report.
  bool named = false;
  for (const Peak& peak : required.vehicles[0].feasibility->peaks)
    if (peak.verdict == Verdict::kInfeasible && required.message.find(peak.quantity) != std::string::npos)
      named = true;
  EXPECT_TRUE(named) << required.message;
  EXPECT_NE(required.message.find("--fit-limits"), std::string::npos) << required.message;
}

TEST(Flyability, FitLimitsWithAMarginKeepsThatMuchInHand) {
  const VehicleModel model = vehicle_model("hummingbird", {});
  const Plan at_limits = plan_keyframes(too_fast(), {.fit_limits = true});
  const Plan in_hand =
      plan_keyframes(too_fast(), {.fit_limits = true, .limit_margin = 0.9, .require_feasible = true});
  ASSERT_EQ(in_hand.status, PlanStatus::kOptimal) << in_hand.message;
  const VehiclePlan& fitted = in_hand.vehicles[0];
  // Feasible against the limits tightened to 90 %, so slower than fitting to the limits
  // themselves; the report is against the real limits.
  EXPECT_EQ(analyze_feasibility(fitted, with_margin(model, 0.9)).verdict, Verdict::kFeasible);
  EXPECT_GT(fitted.end_time(), at_limits.vehicles[0].end_time());
  EXPECT_NE(analyze_feasibility(at_limits.vehicles[0], with_margin(model, 0.9)).verdict, Verdict::kFeasible);
  EXPECT_EQ(fitted.feasibility->find("rotor_1_speed_max")->limit, model.max_rotor_speed);
  EXPECT_GT(fitted.feasibility->applied_time_scale, 1.0);
  // Flown through the thesis's dynamics, it tracks more closely than the plan fitted to the
  // limits themselves. (Both still saturate a rotor command for about 0.06 s: the motor lag
  // k_m asks for commands ω + ω̇/k_m that the feasibility report does not check yet.)
  EXPECT_LT(simulate_flight(fitted, model).rmse, simulate_flight(at_limits.vehicles[0], model).rmse);
}

TEST(Flyability, AMarginTightensEveryLimit) {
  const VehicleModel model = vehicle_model("hummingbird", {});
  const VehicleModel tight = with_margin(model, 0.8);
  EXPECT_DOUBLE_EQ(tight.max_rotor_speed, 0.8 * model.max_rotor_speed);
  EXPECT_DOUBLE_EQ(tight.min_rotor_speed, model.min_rotor_speed / 0.8);
  EXPECT_DOUBLE_EQ(tight.max_tilt, 0.8 * model.max_tilt);
  EXPECT_DOUBLE_EQ(tight.max_body_rate_xy, 0.8 * model.max_body_rate_xy);
  EXPECT_DOUBLE_EQ(tight.max_yaw_rate, 0.8 * model.max_yaw_rate);
  EXPECT_EQ(with_margin(model, 1.0).max_rotor_speed, model.max_rotor_speed);
  EXPECT_THROW(with_margin(model, 0.0), std::invalid_argument);
  EXPECT_THROW(with_margin(model, 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::planner

namespace snapplan::planner {
namespace {

// Yaw 3.0 then −3.0 over 1 s (issue 19): the same headings 0.28 rad apart.
Problem yaw_turn(bool wrap) {
  ProblemBuilder builder;
  builder.vehicle("quad").keyframe(0.0, {0, 0, 1}).yaw(3.0).keyframe(1.0, {1, 0, 1}).yaw(-3.0);
  Problem problem = builder.build();
  problem.yaw_wrap = wrap;
  return problem;
}

TEST(Yaw, GivenYawsTurnTheShortWayAndThePlanSaysSo) {
  const double turn = 2.0 * std::numbers::pi - 6.0;  // 0.2832 rad
  const Plan wrapped = plan_keyframes(yaw_turn(true));
  ASSERT_EQ(wrapped.status, PlanStatus::kOptimal);
  const VehiclePlan& quad = wrapped.vehicles[0];
  EXPECT_NEAR(quad.yaw(1.0) - quad.yaw(0.0), turn, 1e-12);
  ASSERT_EQ(wrapped.warnings.size(), 1u);
  EXPECT_EQ(wrapped.warnings[0].path, "vehicles[0].keyframes[1].yaw");
  EXPECT_NE(wrapped.warnings[0].reason.find("yaw_wrap"), std::string::npos);
  // Rest to rest in yaw (k_ψ = 2): the minimum-acceleration profile peaks at 1.5 × turn / T.
  const double peak = 1.5 * turn / 1.0;
  EXPECT_NEAR(quad.yaw(0.5, 1), peak, 1e-9);
  const Plan as_given = plan_keyframes(yaw_turn(false));
  EXPECT_NEAR(as_given.vehicles[0].yaw(1.0), -3.0, 1e-12);
  EXPECT_NEAR(as_given.vehicles[0].yaw(0.5, 1), -1.5 * 6.0, 1e-9);  // the long way: 9 rad/s
  EXPECT_TRUE(as_given.warnings.empty());
}

TEST(Yaw, AYawBeyondATurnIsWarnedAboutAsDegrees) {
  ProblemBuilder builder;
  builder.vehicle("quad").keyframe(0.0, {0, 0, 1}).keyframe(1.0, {1, 0, 1}).yaw(90.0);
  const Problem problem = builder.build();
  const std::vector<ValidationError> warnings = yaw_warnings(problem);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].path, "vehicles[0].keyframes[1].yaw");
  EXPECT_NE(warnings[0].reason.find("radians"), std::string::npos) << warnings[0].reason;
  // Planned: moved to the nearest turn from 0 (and said), and warned about as given.
  const Plan plan = plan_keyframes(problem);
  ASSERT_EQ(plan.warnings.size(), 2u);
  EXPECT_NEAR(plan.vehicles[0].yaw(1.0), 90.0 - 14 * 2.0 * std::numbers::pi, 1e-9);
  EXPECT_NE(plan.warnings[1].reason.find("radians"), std::string::npos);
  // Warnings travel in plan files.
  const PlanReadResult read = read_plan_text(write_plan_text(plan));
  ASSERT_TRUE(read.plan) << to_string(read.errors.front());
  ASSERT_EQ(read.plan->warnings.size(), 2u);
  EXPECT_EQ(read.plan->warnings[1].reason, plan.warnings[1].reason);
  // A heading winding over turns (0, 3, 6, 9, 12 rad: each within half a turn of the one before)
  // is no mistake: no note. A jump to 90 after it is.
  ProblemBuilder winding;
  VehicleBuilder& quad = winding.vehicle("quad");
  for (int k = 0; k <= 4; ++k) quad.keyframe(k, {1.0 * k, 0, 1}).yaw(3.0 * k);
  EXPECT_TRUE(yaw_warnings(winding.build()).empty());
  quad.keyframe(5, {5, 0, 1}).yaw(90.0);
  const std::vector<ValidationError> jump = yaw_warnings(winding.build());
  ASSERT_EQ(jump.size(), 1u);
  EXPECT_EQ(jump[0].path, "vehicles[0].keyframes[5].yaw");
}

TEST(Yaw, HoldKeepsTheHeadingOfTheKeyframeBefore) {
  // A turn to 1.2 rad at the middle keyframe, then "hold" at the end: no turn back to the
  // default 0 (which an absent end yaw would be).
  const auto read = read_problem_text(R"({"format": "snapplan.problem/1",
      "vehicles": [{"id": "q", "keyframes": [{"t": 0, "position": [0, 0, 1]},
                                             {"t": 1, "position": [1, 0, 1], "yaw": 1.2},
                                             {"t": 2, "position": [2, 0, 1], "yaw": "hold"}]}]})");
  ASSERT_TRUE(read.problem) << to_string(read.errors.front());
  EXPECT_TRUE(read.problem->vehicles[0].keyframes[2].yaw_hold);
  const Plan held = plan_keyframes(*read.problem);
  ASSERT_EQ(held.status, PlanStatus::kOptimal) << held.message;
  EXPECT_NEAR(held.vehicles[0].yaw(2.0), 1.2, 1e-12);
  EXPECT_NEAR(held.vehicles[0].yaw(2.0, 1), 0.0, 1e-12);  // the end still rests
  EXPECT_TRUE(held.warnings.empty());
  // The builder says the same; "hold" with no earlier yaw is an error with its path.
  ProblemBuilder builder;
  builder.vehicle("q")
      .keyframe(0, {0, 0, 1})
      .keyframe(1, {1, 0, 1})
      .yaw(1.2)
      .keyframe(2, {2, 0, 1})
      .yaw_hold();
  EXPECT_NEAR(plan_keyframes(builder.build()).vehicles[0].yaw(2.0), 1.2, 1e-12);
  ProblemBuilder first;
  first.vehicle("q").keyframe(0, {0, 0, 1}).yaw_hold().keyframe(1, {1, 0, 1});
  try {
    first.build();
    ADD_FAILURE() << "hold at the first keyframe was accepted";
  } catch (const InvalidProblem& e) {
    EXPECT_EQ(e.errors().front().path, "vehicles[0].keyframes[0].yaw");
  }
  const auto orphan = read_problem_text(R"({"format": "snapplan.problem/1",
      "vehicles": [{"id": "q", "keyframes": [{"t": 0, "position": [0, 0, 1], "yaw": "hold"},
                                             {"t": 1, "position": [1, 0, 1], "yaw": "north"}]}]})");
  ASSERT_FALSE(orphan.problem);
  std::vector<std::string> paths;
  for (const ValidationError& error : orphan.errors) paths.push_back(error.path);
  EXPECT_NE(std::find(paths.begin(), paths.end(), "vehicles[0].keyframes[1].yaw"), paths.end());  // "north"
}

TEST(Yaw, TheProblemFileCanKeepYawsAsGiven) {
  const auto read = read_problem_text(R"({"format": "snapplan.problem/1", "yaw_wrap": false,
      "vehicles": [{"id": "q", "keyframes": [{"t": 0, "position": [0, 0, 1], "yaw": 3.0},
                                             {"t": 1, "position": [1, 0, 1], "yaw": -3.0}]}]})");
  ASSERT_TRUE(read.problem);
  EXPECT_FALSE(read.problem->yaw_wrap);
  EXPECT_TRUE(planned_yaws(*read.problem).empty());  // kept as given
  const auto bad = read_problem_text(R"({"format": "snapplan.problem/1", "yaw_wrap": 1,
      "vehicles": [{"id": "q", "keyframes": [{"t": 0, "position": [0, 0, 1]}, {"t": 1, "position": [1, 0, 1]}]}]})");
  ASSERT_FALSE(bad.problem);
  EXPECT_EQ(bad.errors.front().path, "yaw_wrap");
}

}  // namespace
}  // namespace snapplan::planner
