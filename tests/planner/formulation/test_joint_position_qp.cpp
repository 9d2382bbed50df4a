// Continuous-time inequality rows (Guarantee::kContinuous, joint_position_qp.h): on seeded
// random corridors (1–20 cm), boxes and velocity/acceleration bounds, every plan holds every
// constraint at 10⁵ points per segment (a brute-force check written here, not the planner's
// dense check) and at its certified bound; the continuous optimum is never below the sampled
// one (a restriction) nor below the many-sample relaxation, and refinement drives it to that
// limit on Fig. 6.1.
#include "scenarios.h"
#include "snapplan/planner/formulation/joint_position_qp.h"
#include "snapplan/planner/keyframe_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace snapplan::planner {
namespace {

constexpr int kPoints = 100000;  // per segment, ends included

Eigen::Vector3d position(const VehiclePlan& plan, double t, int derivative = 0) {
  return {plan.axes[0].evaluate(t, derivative), plan.axes[1].evaluate(t, derivative),
          plan.axes[2].evaluate(t, derivative)};
}

// The worst excess over every corridor (‖δ‖∞ − d per world axis), box (A p − b) and bound of
// the vehicle, at kPoints times per segment: ≤ 0 where all hold.
double brute_force_excess(const Vehicle& vehicle, const VehiclePlan& plan) {
  double worst = -INFINITY;
  auto times = [&](int segment, auto check) {
    const double t0 = vehicle.keyframes[segment].time, t1 = vehicle.keyframes[segment + 1].time;
    for (int j = 0; j < kPoints; ++j) check(t0 + (t1 - t0) * j / (kPoints - 1.0));
  };
  for (const Corridor& corridor : vehicle.corridors) {
    Eigen::Vector3d start, end;
    for (int a = 0; a < 3; ++a) {
      start[a] = *vehicle.keyframes[corridor.segment].fixed[a][0];
      end[a] = *vehicle.keyframes[corridor.segment + 1].fixed[a][0];
    }
    const Eigen::Vector3d tangent = (end - start).normalized();
    times(corridor.segment, [&](double t) {
      const Eigen::Vector3d d = position(plan, t) - start;
      worst = std::max(worst, (d - d.dot(tangent) * tangent).lpNorm<Eigen::Infinity>() - corridor.half_width);
    });
  }
  for (const PolytopeCorridor& polytope : vehicle.polytopes)
    times(polytope.segment, [&](double t) {
      const Eigen::Vector3d p = position(plan, t);
      for (size_t r = 0; r < polytope.normals.size(); ++r)
        worst = std::max(worst, Eigen::Vector3d(polytope.normals[r].data()).dot(p) - polytope.offsets[r]);
    });
  for (const DerivativeBound& bound : vehicle.bounds)
    for (int w = 0; w + 1 < static_cast<int>(vehicle.keyframes.size()); ++w)
      times(w, [&](double t) {
        const Eigen::Vector3d v = position(plan, t, bound.derivative);
        for (int a = 0; a < 3; ++a) {
          if (bound.max[a]) worst = std::max(worst, v[a] - *bound.max[a]);
          if (bound.min[a]) worst = std::max(worst, *bound.min[a] - v[a]);
        }
      });
  return worst;
}

Problem with_guarantee(Problem problem, Guarantee guarantee) {
  Vehicle& vehicle = problem.vehicles[0];
  for (Corridor& c : vehicle.corridors) c.guarantee = guarantee;
  for (PolytopeCorridor& p : vehicle.polytopes) p.guarantee = guarantee;
  for (DerivativeBound& b : vehicle.bounds) b.guarantee = guarantee;
  return problem;
}

// A random chain of 2–4 segments with a corridor of 1–20 cm on one segment, on every other
// problem a box around the last segment, and velocity or acceleration bounds at 80–100 % of
// the unconstrained plan's peak on x and y.
Problem random_problem(std::mt19937& rng, int trial) {
  std::uniform_real_distribution<double> position(-2.0, 2.0), width(0.01, 0.2), fraction(0.8, 1.0);
  const int segments = 2 + trial % 3;
  std::vector<Keyframe> keyframes;
  for (int i = 0; i <= segments; ++i)
    keyframes.push_back(scenarios::point(1.0 * i, position(rng), position(rng), 1.5 + 0.3 * position(rng)));
  Problem problem = scenarios::with_rest_ends(keyframes);
  Vehicle& vehicle = problem.vehicles[0];
  vehicle.corridors.push_back({trial % segments, width(rng)});
  if (trial % 2 == 0)
    vehicle.polytopes.push_back(
        scenarios::box_around_segment(keyframes, segments - 1, 0.2, Guarantee::kContinuous));
  const Plan free_plan = plan_keyframes(problem, {.feasibility = false});
  DerivativeBound bound;
  bound.derivative = 1 + trial % 2;
  for (int a = 0; a < 2; ++a) {
    double peak = 0.0;
    for (double t = 0.0; t <= keyframes.back().time; t += 0.005)
      peak = std::max(peak, std::abs(free_plan.vehicles[0].axes[a].evaluate(t, bound.derivative)));
    bound.max[a] = fraction(rng) * peak;
    bound.min[a] = -*bound.max[a];
  }
  vehicle.bounds.push_back(bound);
  return problem;
}

// Tolerances: the QP solves to ~1e-12 relative; 1e-9 in SI units (m, m/s, m/s²) is far below
// any excess sampling leaves (millimetres) and far above rounding. A problem the continuous
// guarantee finds infeasible must be infeasible at 1000 samples too (a relaxation).
TEST(ContinuousConstraints, RandomFamiliesHoldEverywhereAndCostNoLessThanSampled) {
  std::mt19937 rng(21);
  int planned = 0, sampled_violations = 0, infeasible = 0, sampled_lies = 0;
  double worst_continuous = -INFINITY, worst_sampled = -INFINITY;
  for (int trial = 0; trial < 16; ++trial) {
    const Problem problem = random_problem(rng, trial);
    const Plan continuous = plan_keyframes(problem, {.feasibility = false});
    const Problem at_samples = with_guarantee(problem, Guarantee::kSamples);
    const Plan sampled = plan_keyframes(at_samples, {.feasibility = false});
    if (!continuous.ok()) {
      EXPECT_EQ(continuous.status, PlanStatus::kInfeasible) << continuous.report();
      Problem relaxed = at_samples;
      for (Corridor& c : relaxed.vehicles[0].corridors) c.samples = 1000;
      for (PolytopeCorridor& p : relaxed.vehicles[0].polytopes) p.samples = 1000;
      for (DerivativeBound& b : relaxed.vehicles[0].bounds) b.samples = 1000;
      const Plan relaxation = plan_keyframes(relaxed, {.feasibility = false});
      // Honest: the 1000-sample relaxation is infeasible too, so no trajectory exists.
      EXPECT_EQ(relaxation.status, PlanStatus::kInfeasible) << "trial " << trial;
      ++infeasible;
      sampled_lies += sampled.ok();  // at 8 samples a "plan" of a problem that has none
      continue;
    }
    ++planned;
    const VehiclePlan& plan = continuous.vehicles[0];
    const double excess = brute_force_excess(problem.vehicles[0], plan);
    worst_continuous = std::max(worst_continuous, excess);
    EXPECT_LE(excess, 1e-9) << "trial " << trial;
    ASSERT_TRUE(plan.continuous) << "trial " << trial;
    EXPECT_LE(plan.continuous->certified_excess, 1e-9) << "trial " << trial;
    // The certificate bounds the brute-force excess from above, and refinement (to 1e-4 at
    // Greville points) leaves it close: within 1e-3 of it.
    EXPECT_LE(excess, plan.continuous->certified_excess + 1e-12) << "trial " << trial;
    EXPECT_LE(plan.continuous->certified_excess - excess, 1e-3) << "trial " << trial;
    if (sampled.ok()) {
      EXPECT_GE(continuous.cost, sampled.cost * (1.0 - 1e-9)) << "trial " << trial;
      const double sampled_excess = brute_force_excess(problem.vehicles[0], sampled.vehicles[0]);
      worst_sampled = std::max(worst_sampled, sampled_excess);
      sampled_violations += sampled_excess > 1e-6;
    }
  }
  std::printf(
      "%d of 16 planned, %d infeasible (8 samples returned a plan for %d of those); worst excess "
      "continuous %.3g, sampled %.3g (%d sampled plans violate)\n",
      planned, infeasible, sampled_lies, worst_continuous, worst_sampled, sampled_violations);
  EXPECT_GE(planned, 8);
  EXPECT_GT(sampled_violations, 0);  // otherwise this family cannot tell the guarantees apart
}

// Fig. 6.1 (5 cm corridor): at its 8 samples the plan leaves the corridor by millimetres;
// continuous, it holds everywhere; as the tolerance tightens the cost falls towards the
// optimum at 1000 samples (a relaxation: a lower bound of the continuous optimum).
TEST(ContinuousConstraints, RefinementConvergesOnFigureSixOne) {
  const Problem problem = scenarios::figure_6_1();
  const Plan sampled = plan_keyframes(with_guarantee(problem, Guarantee::kSamples), {.feasibility = false});
  ASSERT_TRUE(sampled.ok());
  const double sampled_excess = brute_force_excess(problem.vehicles[0], sampled.vehicles[0]);
  EXPECT_GT(sampled_excess, 1e-3);
  Problem dense = with_guarantee(problem, Guarantee::kSamples);
  dense.vehicles[0].corridors[0].samples = 1000;
  const Plan relaxation = plan_keyframes(dense, {.feasibility = false});
  ASSERT_TRUE(relaxation.ok());
  std::printf("samples 8: cost %.8g, excess %.3g m; samples 1000: cost %.8g\n", sampled.cost, sampled_excess,
              relaxation.cost);
  double previous = INFINITY;
  for (double tolerance : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7}) {
    const Plan plan = plan_keyframes(
        problem, {.continuous_tolerance = tolerance, .continuous_rounds = 30, .feasibility = false});
    ASSERT_TRUE(plan.ok());
    const ContinuousGuarantee& c = *plan.vehicles[0].continuous;
    const double excess = brute_force_excess(problem.vehicles[0], plan.vehicles[0]);
    std::printf(
        "tolerance %.0e: cost %.8g (+%.2e over 1000 samples), %d rounds, %d intervals, excess %.2g m\n",
        tolerance, plan.cost, plan.cost / relaxation.cost - 1.0, c.rounds, c.intervals, excess);
    EXPECT_LE(excess, 1e-9);
    EXPECT_GE(plan.cost, relaxation.cost * (1.0 - 1e-9));
    EXPECT_LE(plan.cost, previous * (1.0 + 1e-9));  // a finer tolerance never costs more
    previous = plan.cost;
  }
  EXPECT_LT(previous / relaxation.cost - 1.0, 1e-4);
}

// The refinement's work is bounded before it is done: with room for 80 inequality rows (the
// corridor starts with 60: 6 families × 10 control points), it stops early, and the plan it
// returns still holds everywhere (coarser rows are still sound) at no lower cost.
TEST(ContinuousConstraints, RowLimitStopsRefinementAndStaysSound) {
  const Problem problem = scenarios::figure_6_1();
  const Plan free = plan_keyframes(problem, {.feasibility = false});
  const Plan limited = plan_keyframes(problem, {.continuous_max_rows = 80, .feasibility = false});
  ASSERT_TRUE(free.ok() && limited.ok()) << limited.report();
  EXPECT_LE(limited.statistics.inequalities, 80);
  EXPECT_LT(limited.vehicles[0].continuous->rounds, free.vehicles[0].continuous->rounds);
  EXPECT_LE(brute_force_excess(problem.vehicles[0], limited.vehicles[0]), 1e-9);
  EXPECT_GE(limited.cost, free.cost * (1.0 - 1e-12));
}

}  // namespace
}  // namespace snapplan::planner
