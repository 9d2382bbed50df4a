// The exact gradient of the optimal cost in segment durations (envelope theorem, §6.2.1
// (6.6)) against central finite differences of re-solved plans along the simplex ΣT = t_m.
#include "scenarios.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/segment_times.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

namespace snapplan::planner {
namespace {

// Central differences of the planned cost along e_i − e_j (which keeps Σ T fixed), with a
// step of 1e-4 of the mean duration: truncation O(h²) ≈ 1e-8 relative, rounding ≈ 1e-12.
double directional_difference(const Problem& problem, int i, int j) {
  const auto& keyframes = problem.vehicles[0].keyframes;
  const double h = 1e-4 * (keyframes.back().time - keyframes.front().time) / (keyframes.size() - 1.0);
  auto cost_moved = [&](double step) {
    Problem moved = problem;
    auto& k = moved.vehicles[0].keyframes;
    // T_i += step, T_j −= step: shift the keyframes between the two segments.
    for (size_t w = 0; w + 1 < k.size(); ++w) {
      const double shift = (static_cast<int>(w) == i ? step : 0.0) - (static_cast<int>(w) == j ? step : 0.0);
      for (size_t later = w + 1; later < k.size(); ++later) k[later].time += shift;
    }
    const Plan plan = plan_keyframes(moved);
    EXPECT_TRUE(plan.ok()) << plan.report();
    return plan.cost;
  };
  return (cost_moved(h) - cost_moved(-h)) / (2.0 * h);
}

TEST(SegmentTimes, ExactGradientMatchesCentralDifferences) {
  std::mt19937 rng(66);
  std::uniform_real_distribution<double> position(-3.0, 3.0), duration(0.6, 2.5);
  for (int trial = 0; trial < 8; ++trial) {
    const int segments = 2 + trial % 4;
    std::vector<Keyframe> keyframes;
    double t = 0.0;
    for (int i = 0; i <= segments; ++i) {
      keyframes.push_back(scenarios::point(t, position(rng), position(rng), position(rng)));
      t += duration(rng);
    }
    Problem problem = scenarios::with_rest_ends(keyframes);
    if (trial % 2 == 1) problem.vehicles[0].keyframes[1].fixed[0][1] = 0.5;  // an interior velocity
    const DurationGradient exact = position_cost_gradient(problem.vehicles[0], problem.basis);
    const Plan plan = plan_keyframes(problem);
    ASSERT_TRUE(plan.ok());
    EXPECT_NEAR(exact.cost, plan.cost, 1e-10 * plan.cost);
    EXPECT_EQ(exact.solves, 3);
    for (int i = 0; i < segments; ++i)
      for (int j = 0; j < segments; ++j) {
        if (i == j) continue;
        const double expected = directional_difference(problem, i, j);
        EXPECT_NEAR(exact.gradient[i] - exact.gradient[j], expected, 1e-6 * (std::abs(expected) + 1e-3 * plan.cost))
            << "trial " << trial << " direction e" << i << " - e" << j;
      }
  }
}

// Fig. 6.2 in spirit: three segments, a poor initial split of the total time.
Problem three_segments() {
  return scenarios::with_rest_ends({scenarios::point(0.0, 0, 0, 1), scenarios::point(0.6, 1, 0.2, 1),
                                    scenarios::point(3.4, 1.5, 1.5, 1.2), scenarios::point(4.0, 3, 1, 1)});
}

// The descent's optimum equals a grid search over the 2-D simplex T₁ + T₂ + T₃ = 4 s (step
// 0.02 s, then a 0.0005 s grid around the best point): cost to 1e-6 relative, times to
// within the fine grid's resolution. Every accepted iterate decreases the cost; Σ T stays
// 4 s to 1e-12; T stays above its minimum.
TEST(SegmentTimes, DescentMatchesGridSearchOverTheSimplex) {
  const Problem problem = three_segments();
  const double total = 4.0, minimum = 0.02 * total / 3;
  auto cost = [&](double t1, double t2) {
    return position_cost_gradient(with_durations(problem.vehicles[0], {t1, t2, total - t1 - t2}), problem.basis).cost;
  };
  double best = INFINITY, best_t1 = 0, best_t2 = 0;
  for (double t1 = minimum; t1 < total; t1 += 0.02)
    for (double t2 = minimum; t1 + t2 < total - minimum; t2 += 0.02)
      if (const double c = cost(t1, t2); c < best) best = c, best_t1 = t1, best_t2 = t2;
  const double coarse_t1 = best_t1, coarse_t2 = best_t2;
  for (double t1 = coarse_t1 - 0.02; t1 <= coarse_t1 + 0.02; t1 += 0.0005)
    for (double t2 = coarse_t2 - 0.02; t2 <= coarse_t2 + 0.02; t2 += 0.0005)
      if (const double c = cost(t1, t2); c < best) best = c, best_t1 = t1, best_t2 = t2;

  const SegmentTimeResult result = optimize_segment_times(problem.vehicles[0], problem.basis);
  ASSERT_TRUE(result.converged);
  EXPECT_LE(result.cost_history.back(), best * (1 + 1e-6));
  EXPECT_NEAR(result.cost_history.back(), best, 1e-6 * best);
  EXPECT_NEAR(result.durations[0], best_t1, 0.001);
  EXPECT_NEAR(result.durations[1], best_t2, 0.001);
  for (size_t i = 1; i < result.cost_history.size(); ++i) EXPECT_LE(result.cost_history[i], result.cost_history[i - 1]);
  double sum = 0.0;
  for (double T : result.durations) {
    sum += T;
    EXPECT_GE(T, minimum);
  }
  EXPECT_NEAR(sum, total, 1e-12);
  EXPECT_LT(result.cost_history.back(), 0.5 * result.cost_history.front());  // the poor split costs much more
}

// The thesis's finite-difference descent reaches the same optimum (1e-6) with more solves.
TEST(SegmentTimes, ExactGradientNeedsFewerSolvesThanFiniteDifferences) {
  const Problem problem = three_segments();
  const SegmentTimeResult exact = optimize_segment_times(problem.vehicles[0], problem.basis);
  const SegmentTimeResult differences = optimize_segment_times(
      problem.vehicles[0], problem.basis, {.gradient = SegmentTimeGradient::kFiniteDifference});
  ASSERT_TRUE(exact.converged && differences.converged);
  EXPECT_NEAR(exact.cost_history.back(), differences.cost_history.back(), 1e-6 * exact.cost_history.back());
  EXPECT_LT(exact.solves, differences.solves);
}

// L-BFGS on the softmax reparametrisation reaches the same optimum (1e-6) and keeps the
// bounds and the total by construction; the solve counts of the three methods are printed.
TEST(SegmentTimes, LbfgsReachesTheSameOptimum) {
  const Problem problem = three_segments();
  const SegmentTimeResult descent = optimize_segment_times(problem.vehicles[0], problem.basis);
  const SegmentTimeResult lbfgs = optimize_segment_times_lbfgs(problem.vehicles[0], problem.basis);
  ASSERT_TRUE(descent.converged && lbfgs.converged);
  EXPECT_NEAR(lbfgs.cost_history.back(), descent.cost_history.back(), 1e-6 * descent.cost_history.back());
  double sum = 0.0;
  for (double T : lbfgs.durations) {
    sum += T;
    EXPECT_GE(T, 0.02 * 4.0 / 3);
  }
  EXPECT_NEAR(sum, 4.0, 1e-12);
  for (size_t i = 1; i < lbfgs.cost_history.size(); ++i) EXPECT_LE(lbfgs.cost_history[i], lbfgs.cost_history[i - 1]);
  std::printf("solves: finite differences %d, exact-gradient descent %d, L-BFGS %d\n",
              optimize_segment_times(problem.vehicles[0], problem.basis,
                                     {.gradient = SegmentTimeGradient::kFiniteDifference}).solves,
              descent.solves, lbfgs.solves);
}

TEST(SegmentTimes, RejectsVehiclesWithInequalities) {
  const Problem problem = scenarios::figure_6_1();
  EXPECT_THROW(position_cost_gradient(problem.vehicles[0], problem.basis), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::planner
