// The exact gradient of the optimal cost in segment durations (envelope theorem, §6.2.1
// (6.6)) against central finite differences of re-solved plans along the simplex ΣT = t_m.
#include "scenarios.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/segment_times.h"

#include <gtest/gtest.h>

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

TEST(SegmentTimes, RejectsVehiclesWithInequalities) {
  const Problem problem = scenarios::figure_6_1();
  EXPECT_THROW(position_cost_gradient(problem.vehicles[0], problem.basis), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::planner
