// Nondimensionalisation (formulation/nondimensional.h, thesis §6.2.1 (6.4)–(6.5)) against its
// closed forms: α, T̃, β₁, β₂ computed by hand, the map back compared with the real polynomial
// β₁ + β₂ w̃((t − t₀)/α) point by point, and the cost factor with the two costs integrated.
#include "snapplan/planner/formulation/nondimensional.h"

#include "snapplan/planner/polynomial/piecewise_polynomial.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace snapplan::planner {
namespace {

Keyframe at(double time, double x, double y, double z) {
  Keyframe keyframe;
  keyframe.time = time;
  keyframe.fixed[0][0] = x;  // fixed[axis][order]
  keyframe.fixed[1][0] = y;
  keyframe.fixed[2][0] = z;
  return keyframe;
}

// Keyframes at 0, 1 and 4 s: mean duration 2 s, so α = 1 s and T̃ = (1, 3). Positions x: 2, 5,
// −4 → β₁ = 2, deviations 3 and −6: β₂ = −6 (the largest deviation, with its sign).
TEST(NondimensionalFrame, TimeUnitDurationsAndAxisScalingsAreTheClosedForms) {
  const std::vector<Keyframe> keyframes = {at(0.0, 2.0, 1.0, 0.0), at(1.0, 5.0, 1.0, 0.0),
                                           at(4.0, -4.0, 3.0, 0.5)};
  const NondimensionalFrame frame(keyframes);
  EXPECT_DOUBLE_EQ(frame.time_unit, 1.0);
  ASSERT_EQ(frame.durations.size(), 2u);
  EXPECT_DOUBLE_EQ(frame.durations[0], 1.0);
  EXPECT_DOUBLE_EQ(frame.durations[1], 3.0);
  EXPECT_DOUBLE_EQ(frame.axes[0].shift, 2.0);
  EXPECT_DOUBLE_EQ(frame.axes[0].scale, -6.0);
  EXPECT_DOUBLE_EQ(frame.axes[1].shift, 1.0);
  EXPECT_DOUBLE_EQ(frame.axes[1].scale, 2.0);
  // Nondimensional fixed values: the largest is +1 and none exceeds 1 in magnitude.
  const std::vector<FixedValues> x = frame.fixed_values(keyframes, 0);
  ASSERT_EQ(x.size(), 3u);
  EXPECT_DOUBLE_EQ(*x[0][0], 0.0);
  EXPECT_DOUBLE_EQ(*x[1][0], -0.5);
  EXPECT_DOUBLE_EQ(*x[2][0], 1.0);
}

// Shared position scale: every axis takes the largest |β₂| and keeps its own sign.
TEST(NondimensionalFrame, SharedPositionScaleKeepsSigns) {
  const std::vector<Keyframe> keyframes = {at(0.0, 2.0, 1.0, 0.0), at(1.0, 5.0, 1.0, 0.0),
                                           at(4.0, -4.0, 3.0, 0.5)};
  NondimensionalFrame frame(keyframes);
  frame.share_position_scale();
  EXPECT_DOUBLE_EQ(frame.axes[0].scale, -6.0);
  EXPECT_DOUBLE_EQ(frame.axes[1].scale, 6.0);
  EXPECT_DOUBLE_EQ(frame.axes[2].scale, 6.0);
}

// A random nondimensional solution maps back to the polynomial w(t) = β₁ + β₂ w̃((t − t₀)/α)
// with every derivative scaled by α⁻ᵈ (relative 1e-12: one rounding per coefficient), and
// the real cost is cost_factor × the nondimensional one (relative 1e-12).
TEST(NondimensionalFrame, MapBackIsTheExactChangeOfVariables) {
  std::vector<Keyframe> keyframes = {at(1.0, 0.3, 0.0, 0.0), at(1.7, 1.1, 0.0, 0.0), at(3.2, -0.4, 0.0, 0.0)};
  const NondimensionalFrame frame(keyframes);
  const double alpha = frame.time_unit;
  EXPECT_DOUBLE_EQ(alpha, 0.55);  // half the mean of 0.7 s and 1.5 s
  const auto basis = LegendreBasis::get(10, 4);
  std::mt19937 rng(17);
  std::normal_distribution<double> normal;
  Eigen::VectorXd solution(20);
  for (double& c : solution) c = normal(rng);
  AxisCoefficients real;
  ASSERT_TRUE(frame.map_back(*basis, solution, 0, real));
  const PiecewisePolynomial mapped(basis, {1.0, 1.7, 3.2}, real);
  const double tau_end = frame.durations[0] + frame.durations[1];
  const PiecewisePolynomial nondimensional(basis, {0.0, frame.durations[0], tau_end},
                                           {solution.head(10), solution.tail(10)});
  const AxisScaling x = frame.axes[0];
  for (int i = 0; i <= 50; ++i) {
    const double tau = tau_end * i / 50.0;
    const double t = 1.0 + alpha * tau;
    for (int order = 0; order <= 4; ++order) {
      const double expected = (order == 0 ? x.shift : 0.0) +
                              x.scale * std::pow(alpha, -order) * nondimensional.evaluate(tau, order);
      EXPECT_NEAR(mapped.evaluate(t, order), expected, 1e-12 * (1.0 + std::abs(expected)))
          << "t " << t << " order " << order;
    }
  }
  EXPECT_NEAR(mapped.cost(), frame.cost_factor(0, 4) * nondimensional.cost(), 1e-12 * mapped.cost());
  EXPECT_DOUBLE_EQ(frame.cost_factor(0, 4), x.scale * x.scale * std::pow(alpha, 1 - 2 * 4));
}

}  // namespace
}  // namespace snapplan::planner
