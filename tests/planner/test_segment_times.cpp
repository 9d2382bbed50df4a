// Segment-time optimisation (§6.2.1, (6.6)): the exact gradient of the optimal cost against
// central differences of re-solved plans (with and without active inequalities), the four
// methods against a grid search over the simplex, the time penalty against a closed form,
// pinned keyframes, corridors kept while times move, and the file fields.
#include "scenarios.h"
#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/segment_times.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <random>

namespace snapplan::planner {
namespace {

std::vector<double> durations_of(const Vehicle& vehicle) {
  std::vector<double> T;
  for (size_t w = 0; w + 1 < vehicle.keyframes.size(); ++w)
    T.push_back(vehicle.keyframes[w + 1].time - vehicle.keyframes[w].time);
  return T;
}

// Central differences of the planned cost (the planner, not SegmentCostFunction) along e_i:
// only segment i lengthens, so the total changes too. Step 1e-5 of the mean duration:
// truncation O(h²) ≈ 1e-10 relative, rounding ≈ 1e-12 / 1e-5 = 1e-7 relative at worst.
double planned_cost_difference(const Problem& problem, int i) {
  const auto T = durations_of(problem.vehicles[0]);
  const double h = 1e-5 * std::accumulate(T.begin(), T.end(), 0.0) / T.size();
  auto cost_moved = [&](double step) {
    Problem moved = problem;
    auto& k = moved.vehicles[0].keyframes;
    for (size_t later = i + 1; later < k.size(); ++later) k[later].time += step;
    const Plan plan = plan_keyframes(moved);
    EXPECT_TRUE(plan.ok()) << plan.report();
    return plan.cost;
  };
  return (cost_moved(h) - cost_moved(-h)) / (2.0 * h);
}

void expect_gradient_matches_differences(const Problem& problem, double tolerance, const std::string& label) {
  SegmentCostFunction f(problem.vehicles[0], 0, problem.basis);
  const DurationGradient exact = f.evaluate(durations_of(problem.vehicles[0]));
  ASSERT_TRUE(exact.ok()) << exact.message;
  const Plan plan = plan_keyframes(problem);
  ASSERT_TRUE(plan.ok());
  EXPECT_NEAR(exact.cost, plan.cost, 1e-10 * plan.cost) << label;
  for (int i = 0; i < exact.gradient.size(); ++i) {
    const double expected = planned_cost_difference(problem, i);
    EXPECT_NEAR(exact.gradient[i], expected, tolerance * (std::abs(expected) + 1e-3 * plan.cost))
        << label << ", segment " << i;
  }
}

// The full partial derivatives (not only along Σ T = const), on random equality problems.
TEST(SegmentTimes, ExactGradientMatchesCentralDifferences) {
  std::mt19937 rng(66);
  std::uniform_real_distribution<double> position(-3.0, 3.0), duration(0.6, 2.5);
  for (int trial = 0; trial < 8; ++trial) {
    const int segments = 1 + trial % 5;
    std::vector<Keyframe> keyframes;
    double t = 0.0;
    for (int i = 0; i <= segments; ++i) {
      keyframes.push_back(scenarios::point(t, position(rng), position(rng), position(rng)));
      t += duration(rng);
    }
    Problem problem = scenarios::with_rest_ends(keyframes);
    if (trial % 2 == 1)
      problem.vehicles[0].keyframes.back().fixed[0][1] = 0.5;  // a velocity: cost not homogeneous in T
    expect_gradient_matches_differences(problem, 1e-6, "trial " + std::to_string(trial));
  }
}

// With active inequalities the multipliers of the active sample rows enter (JointPositionQp::
// duration_gradient): corridors (position rows, T-independent) and velocity/acceleration
// bounds (rows that scale with T). Where the active set does not change within ±h the cost
// is smooth, and the difference quotient matches to 1e-5 (the QP's accuracy, ~1e-10, over h).
TEST(SegmentTimes, ExactGradientWithActiveInequalitiesMatchesCentralDifferences) {
  Problem hoops = scenarios::three_hoops();
  {
    const Plan plan = plan_keyframes(hoops);
    ASSERT_GT(plan.statistics.active_constraints, 0);
  }
  expect_gradient_matches_differences(hoops, 1e-5, "three hoops");

  Problem bounded =
      scenarios::with_rest_ends({scenarios::point(0, 0, 0, 1), scenarios::point(1.5, 2, 1, 1),
                                 scenarios::point(3.0, 3, -1, 2), scenarios::point(4.0, 5, 0, 1)});
  // Bounds at 90 % of the free plan's peak x velocity and least y acceleration.
  const Plan free_plan = plan_keyframes(bounded);
  double peak_velocity = 0.0, least_acceleration = 0.0;
  for (double t = 0.0; t <= 4.0; t += 0.001) {
    peak_velocity = std::max(peak_velocity, free_plan.vehicles[0].axes[0].evaluate(t, 1));
    least_acceleration = std::min(least_acceleration, free_plan.vehicles[0].axes[1].evaluate(t, 2));
  }
  DerivativeBound velocity;
  velocity.derivative = 1;
  velocity.max = {0.9 * peak_velocity, std::nullopt, std::nullopt};
  DerivativeBound acceleration;
  acceleration.derivative = 2;
  acceleration.min = {std::nullopt, 0.9 * least_acceleration, std::nullopt};
  bounded.vehicles[0].bounds = {velocity, acceleration};
  const Plan plan = plan_keyframes(bounded);
  ASSERT_TRUE(plan.ok()) << plan.report();
  ASSERT_GT(plan.statistics.active_constraints, 0);
  expect_gradient_matches_differences(bounded, 1e-5, "derivative bounds");
}

// Fig. 6.2 in spirit: three segments, a poor initial split of the total time.
Problem three_segments() {
  return scenarios::with_rest_ends({scenarios::point(0.0, 0, 0, 1), scenarios::point(0.6, 1, 0.2, 1),
                                    scenarios::point(3.4, 1.5, 1.5, 1.2), scenarios::point(4.0, 3, 1, 1)});
}

constexpr SegmentTimeMethod kMethods[] = {SegmentTimeMethod::kFiniteDifference, SegmentTimeMethod::kGradient,
                                          SegmentTimeMethod::kLbfgs, SegmentTimeMethod::kNlopt};

// What every optimiser guarantees: the objective never increases, fixed sums hold to 1e-12,
// every T stays at or above its minimum (up to rounding, 1e-12 relative).
void expect_feasible_and_monotone(const SegmentTimeResult& result, double total) {
  for (size_t i = 1; i < result.objective_history.size(); ++i)
    EXPECT_LE(result.objective_history[i], result.objective_history[i - 1]);
  EXPECT_EQ(result.objective_history.back(), result.objective);
  for (size_t w = 0; w < result.durations.size(); ++w)
    EXPECT_GE(result.durations[w], result.minimum_durations[w] * (1 - 1e-12));
  if (total > 0.0) {
    EXPECT_NEAR(std::accumulate(result.durations.begin(), result.durations.end(), 0.0), total, 1e-12);
  }
}

// Every method's optimum equals a grid search over the 2-D simplex T₁ + T₂ + T₃ = 4 s (step
// 0.02 s, then a 0.0005 s grid around the best point): cost to 1e-6 relative, times within
// the fine grid's resolution.
TEST(SegmentTimes, EveryMethodMatchesGridSearchOverTheSimplex) {
  const Problem problem = three_segments();
  const double total = 4.0, minimum = 0.02 * total / 3;
  SegmentCostFunction f(problem.vehicles[0], 0, problem.basis);
  auto cost = [&](double t1, double t2) { return f.evaluate({t1, t2, total - t1 - t2}).cost; };
  double best = INFINITY, best_t1 = 0, best_t2 = 0;
  for (double t1 = minimum; t1 < total; t1 += 0.02)
    for (double t2 = minimum; t1 + t2 < total - minimum; t2 += 0.02)
      if (const double c = cost(t1, t2); c < best) best = c, best_t1 = t1, best_t2 = t2;
  const double coarse_t1 = best_t1, coarse_t2 = best_t2;
  for (double t1 = coarse_t1 - 0.02; t1 <= coarse_t1 + 0.02; t1 += 0.0005)
    for (double t2 = coarse_t2 - 0.02; t2 <= coarse_t2 + 0.02; t2 += 0.0005)
      if (const double c = cost(t1, t2); c < best) best = c, best_t1 = t1, best_t2 = t2;

  for (SegmentTimeMethod method : kMethods) {
    const SegmentTimeOutcome outcome =
        optimize_segment_times(problem.vehicles[0], 0, problem.basis, {.method = method});
    ASSERT_TRUE(outcome.ok()) << outcome.message;
    const SegmentTimeResult& result = outcome.result;
    EXPECT_TRUE(result.converged) << to_string(method);
    EXPECT_LE(result.cost, best * (1 + 1e-6)) << to_string(method);
    EXPECT_NEAR(result.cost, best, 1e-6 * best) << to_string(method);
    EXPECT_NEAR(result.durations[0], best_t1, 0.001) << to_string(method);
    EXPECT_NEAR(result.durations[1], best_t2, 0.001) << to_string(method);
    expect_feasible_and_monotone(result, total);
    EXPECT_LT(result.cost, 0.5 * result.initial_cost);  // the poor split costs much more
    std::printf("%-17s cost %.9g in %d iterations, %d solves\n", to_string(method), result.cost,
                result.iterations, result.solves);
  }
}

// The thesis's finite-difference descent and the exact-gradient one reach the same optimum
// (1e-6); the exact gradient needs fewer solves, L-BFGS fewer still.
TEST(SegmentTimes, ExactGradientNeedsFewerSolvesThanFiniteDifferences) {
  const Problem problem = three_segments();
  auto run = [&](SegmentTimeMethod method) {
    return optimize_segment_times(problem.vehicles[0], 0, problem.basis, {.method = method}).result;
  };
  const SegmentTimeResult differences = run(SegmentTimeMethod::kFiniteDifference);
  const SegmentTimeResult exact = run(SegmentTimeMethod::kGradient);
  const SegmentTimeResult lbfgs = run(SegmentTimeMethod::kLbfgs);
  EXPECT_NEAR(exact.cost, differences.cost, 1e-6 * exact.cost);
  EXPECT_LT(exact.solves, differences.solves);
  EXPECT_LT(lbfgs.solves, exact.solves);
}

// An interruption (a server's deadline or cancel, RefinementOptions::interrupted) stops every
// method at its next evaluation: after 3 evaluations each stops with at most 3 solves, where
// uninterrupted it takes more; the fastest-times search stops as a failed solve named
// "interrupted"; and a planner whose interruption comes during the optimisation abandons the
// plan (kSolverFailed, "interrupted", no vehicles).
TEST(SegmentTimes, AnInterruptionStopsTheOptimisation) {
  const Problem problem = three_segments();
  for (const SegmentTimeMethod method : {SegmentTimeMethod::kFiniteDifference, SegmentTimeMethod::kGradient,
                                         SegmentTimeMethod::kLbfgs, SegmentTimeMethod::kNlopt}) {
    const SegmentTimeResult whole =
        optimize_segment_times(problem.vehicles[0], 0, problem.basis, {.method = method}).result;
    int polls = 0;
    SegmentTimeOptions options{.method = method};
    options.refinement.interrupted = [&polls] { return ++polls > 3; };
    const SegmentTimeResult stopped =
        optimize_segment_times(problem.vehicles[0], 0, problem.basis, options).result;
    EXPECT_LE(stopped.solves, 3) << to_string(method);
    EXPECT_GT(whole.solves, 3) << to_string(method);
  }
  RefinementOptions refinement;
  refinement.interrupted = [] { return true; };
  const FastestOutcome fastest =
      fastest_durations(problem.vehicles[0], 0, problem.basis, QpBackend::kAuto, refinement);
  EXPECT_EQ(fastest.status, PlanStatus::kSolverFailed);
  EXPECT_EQ(fastest.message, "interrupted");

  Problem timed = problem;
  timed.time.optimize = true;
  int polls = 0;
  PlanOptions plan_options;
  plan_options.interrupted = [&polls] { return ++polls > 2; };  // the first poll is before the vehicle
  const Plan abandoned = KeyframePlanner(plan_options).plan(timed);
  EXPECT_EQ(abandoned.status, PlanStatus::kSolverFailed);
  EXPECT_EQ(abandoned.message, "interrupted");
  EXPECT_TRUE(abandoned.vehicles.empty());
  EXPECT_TRUE(KeyframePlanner().plan(timed).ok());
}

// Free total time, one rest-to-rest segment: f(T) = 100800 Δ²/T⁷ per axis (the closed form
// of the foundation tests), so f + k_T T is least at T* = (7 · 100800 ‖Δ‖² / k_T)^{1/8}.
// Every method finds T* to 1e-4 relative: the objective is flat there (relative change
// ≈ 28 (δT/T)²), so stopping at a relative decrease of 1e-10 fixes T to ~1e-5, not better.
TEST(SegmentTimes, TimePenaltyMatchesTheClosedForm) {
  const Problem problem =
      scenarios::with_rest_ends({scenarios::point(0, 0, 0, 1), scenarios::point(2.0, 3, -1, 2)});
  const double squared = 9 + 1 + 1, k_T = 50.0;
  const double expected = std::pow(7 * 100800 * squared / k_T, 1.0 / 8.0);
  for (SegmentTimeMethod method : kMethods) {
    const SegmentTimeOutcome outcome = optimize_segment_times(problem.vehicles[0], 0, problem.basis,
                                                              {.method = method, .time_penalty = k_T});
    ASSERT_TRUE(outcome.ok()) << outcome.message;
    EXPECT_TRUE(outcome.result.converged) << to_string(method);
    EXPECT_NEAR(outcome.result.durations[0], expected, 1e-4 * expected) << to_string(method);
    const double least = 100800 * squared / std::pow(expected, 7) + k_T * expected;
    EXPECT_NEAR(outcome.result.objective, least, 1e-9 * least) << to_string(method);
    expect_feasible_and_monotone(outcome.result, 0.0);
  }
}

// Plans `problem` with the total free (time penalty k_T) and checks that the optimum is
// stationary along every free segment from `first_free` on: central differences of planned
// costs (independent of our gradient) give ∂f/∂T_w + k_T = 0 to 1e-4 k_T.
Plan expect_stationary_with_penalty(Problem problem, double k_T, int first_free) {
  problem.time.optimize = true;
  problem.time.time_penalty = k_T;
  const Plan plan = plan_keyframes(problem);
  EXPECT_TRUE(plan.ok()) << plan.report();
  if (!plan.ok()) return plan;
  const SegmentTimeResult& result = *plan.vehicles[0].segment_times;
  EXPECT_TRUE(result.converged);
  EXPECT_NE(plan.vehicles[0].end_time(), problem.vehicles[0].keyframes.back().time);  // the total moved
  Problem at_optimum = problem;
  at_optimum.time = {};
  at_optimum.vehicles[0] = with_durations(problem.vehicles[0], result.durations, false);
  for (int i = first_free; i < static_cast<int>(result.durations.size()); ++i)
    EXPECT_NEAR(planned_cost_difference(at_optimum, i) + k_T, 0.0, 1e-4 * k_T) << i;
  return plan;
}

// Free total time, several segments: stationary along every segment, and the objective is
// the cost plus k_T times the total.
TEST(SegmentTimes, TimePenaltyOptimumIsStationary) {
  const Plan plan = expect_stationary_with_penalty(three_segments(), 20.0, 0);
  ASSERT_TRUE(plan.ok());
  const SegmentTimeResult& result = *plan.vehicles[0].segment_times;
  EXPECT_NEAR(result.objective, result.cost + 20.0 * (plan.vehicles[0].end_time() - 0.0),
              1e-9 * result.objective);
}

// Free total with a pinned keyframe: the segment before the pin keeps its time exactly, the
// ones after it are free and stationary.
TEST(SegmentTimes, TimePenaltyWithAPinnedKeyframe) {
  Problem problem = three_segments();
  problem.vehicles[0].keyframes[1].time_fixed = true;  // t = 0.6 s
  const Plan plan = expect_stationary_with_penalty(problem, 20.0, 1);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan.vehicles[0].axes[0].knots()[1], 0.6);
}

// A pinned keyframe keeps its time exactly, each side keeps its own sum, and the optimum is
// the best over the two independent simplices (checked against optimising each half alone).
TEST(SegmentTimes, PinnedKeyframesKeepTheirTimes) {
  Problem problem = scenarios::with_rest_ends({scenarios::point(0, 0, 0, 1), scenarios::point(0.5, 1, 0, 1),
                                               scenarios::point(2.0, 2, 1, 1), scenarios::point(2.4, 3, 1, 1),
                                               scenarios::point(4.0, 4, 0, 1)});
  problem.vehicles[0].keyframes[2].time_fixed = true;
  problem.time.optimize = true;
  const Plan plan = plan_keyframes(problem);
  ASSERT_TRUE(plan.ok()) << plan.report();
  const SegmentTimeResult& result = *plan.vehicles[0].segment_times;
  EXPECT_EQ(plan.vehicles[0].axes[0].knots()[2], 2.0);
  EXPECT_EQ(plan.vehicles[0].end_time(), 4.0);
  EXPECT_NEAR(result.durations[0] + result.durations[1], 2.0, 1e-12);
  EXPECT_NEAR(result.durations[2] + result.durations[3], 2.0, 1e-12);
  EXPECT_NEAR(plan.vehicles[0].cost, result.cost, 1e-9 * result.cost);
  // The reference: a grid over the split of each half (step 0.0005 s around the optimum).
  SegmentCostFunction f(problem.vehicles[0], 0, problem.basis);
  double best = INFINITY;
  for (double a = result.durations[0] - 0.01; a <= result.durations[0] + 0.01; a += 0.0005)
    for (double b = result.durations[2] - 0.01; b <= result.durations[2] + 0.01; b += 0.0005)
      best = std::min(best, f.evaluate({a, 2.0 - a, b, 2.0 - b}).cost);
  EXPECT_LE(result.cost, best * (1 + 1e-9));
}

// The three hoops of the QP issue with times optimised: converged, a lower cost, and every
// corridor still holds (dense check after planning, to the sampling's accuracy).
TEST(SegmentTimes, ThreeHoopsWithTimesOptimised) {
  Problem problem = scenarios::three_hoops();
  const Plan fixed_times = plan_keyframes(problem);
  ASSERT_TRUE(fixed_times.ok());
  problem.time.optimize = true;
  for (SegmentTimeMethod method :
       {SegmentTimeMethod::kGradient, SegmentTimeMethod::kLbfgs, SegmentTimeMethod::kNlopt}) {
    problem.time.method = method;
    const Plan plan = plan_keyframes(problem);
    ASSERT_TRUE(plan.ok()) << plan.report();
    const SegmentTimeResult& result = *plan.vehicles[0].segment_times;
    EXPECT_TRUE(result.converged) << to_string(method);
    EXPECT_NEAR(result.initial_cost, fixed_times.cost, 1e-9 * fixed_times.cost);
    EXPECT_LT(plan.cost, 0.8 * fixed_times.cost) << to_string(method);
    EXPECT_NEAR(plan.cost, result.cost, 1e-8 * result.cost);
    expect_feasible_and_monotone(result, problem.vehicles[0].keyframes.back().time);
    EXPECT_LT(*plan.vehicles[0].constraint_violation.corridor, 5e-3) << to_string(method);  // hoops of 1 cm
    std::printf("%-7s cost %.6g -> %.6g, %d solves, worst corridor excess %.2g m\n", to_string(method),
                result.initial_cost, result.cost, result.solves,
                *plan.vehicles[0].constraint_violation.corridor);
  }
}

// Methods agree on the three hoops to 1e-6 (one optimum, found three ways).
TEST(SegmentTimes, MethodsAgreeWithCorridors) {
  Problem problem = scenarios::three_hoops();
  problem.time.optimize = true;
  std::vector<double> costs;
  for (SegmentTimeMethod method :
       {SegmentTimeMethod::kGradient, SegmentTimeMethod::kLbfgs, SegmentTimeMethod::kNlopt}) {
    problem.time.method = method;
    costs.push_back(plan_keyframes(problem).cost);
  }
  EXPECT_NEAR(costs[1], costs[0], 1e-6 * costs[0]);
  EXPECT_NEAR(costs[2], costs[0], 1e-6 * costs[0]);
}

// Files: the time fields are read, the plan file carries what the optimisation did and
// reads back.
TEST(SegmentTimes, FileFieldsRoundTrip) {
  const std::string text = R"({"format": "snapplan.problem/1",
    "time": {"optimize": true, "total": 5.0, "method": "gradient"},
    "vehicles": [{"id": "a", "keyframes": [
      {"t": 0, "position": [0, 0, 1]}, {"t": 1, "position": [1, 0, 1]},
      {"t": 2, "t_fixed": true, "position": [2, 1, 1]}, {"t": 4, "position": [3, 0, 1]}]}]})";
  const ProblemReadResult read = read_problem_text(text);
  ASSERT_TRUE(read.problem) << (read.errors.empty() ? "" : to_string(read.errors.front()));
  EXPECT_TRUE(read.problem->time.optimize);
  EXPECT_EQ(read.problem->time.method, SegmentTimeMethod::kGradient);
  EXPECT_TRUE(read.problem->vehicles[0].keyframes[2].time_fixed);
  const Plan plan = plan_keyframes(*read.problem);
  ASSERT_TRUE(plan.ok()) << plan.report();
  EXPECT_EQ(plan.vehicles[0].end_time(), 5.0);
  EXPECT_EQ(plan.vehicles[0].axes[0].knots()[2], 2.0);
  const SegmentTimeResult& result = *plan.vehicles[0].segment_times;
  EXPECT_NEAR(result.initial_durations[2], 3.0, 1e-12);  // 2 → 4 s stretched to 2 → 5 s
  const PlanReadResult back = read_plan_text(write_plan_text(plan));
  ASSERT_TRUE(back.plan) << (back.errors.empty() ? "" : to_string(back.errors.front()));
  const SegmentTimeResult& reread = *back.plan->vehicles[0].segment_times;
  EXPECT_EQ(reread.durations, result.durations);
  EXPECT_EQ(reread.objective_history, result.objective_history);
  EXPECT_EQ(reread.solves, result.solves);
  EXPECT_EQ(reread.method, result.method);
}

struct BadTimeCase {
  const char* name;
  const char* time;      // the "time" member
  const char* keyframe;  // extra members of keyframe 1
  const char* path;      // the error's path
};
class BadTimeField : public testing::TestWithParam<BadTimeCase> {};
TEST_P(BadTimeField, IsRejectedWithItsPath) {
  const BadTimeCase& c = GetParam();
  const std::string text =
      std::string(R"({"format": "snapplan.problem/1", "time": )") + c.time +
      R"(, "vehicles": [{"id": "a", "keyframes": [{"t": 0, "position": [0, 0, 1]}, {"t": 1, )" + c.keyframe +
      R"("position": [1, 0, 1]}, {"t": 2, "position": [2, 0, 1]}]}]})";
  const ProblemReadResult read = read_problem_text(text);
  ASSERT_FALSE(read.problem);
  ASSERT_FALSE(read.errors.empty());
  EXPECT_EQ(read.errors.front().path, c.path) << to_string(read.errors.front());
}
INSTANTIATE_TEST_SUITE_P(
    Classes, BadTimeField,
    testing::Values(
        BadTimeCase{"negative_total", R"({"optimize": true, "total": -1})", "", "time.total"},
        BadTimeCase{"negative_penalty", R"({"optimize": true, "time_penalty": -1})", "", "time.time_penalty"},
        BadTimeCase{"penalty_without_optimize", R"({"time_penalty": 3})", "", "time.time_penalty"},
        BadTimeCase{"total_without_optimize", R"({"total": 3})", "", "time.total"},
        BadTimeCase{"unknown_method", R"({"optimize": true, "method": "newton"})", "", "time.method"},
        BadTimeCase{"optimize_not_boolean", R"({"optimize": 1})", "", "time.optimize"},
        BadTimeCase{"unknown_field", R"({"optimize": true, "totl": 3})", "", "time.totl"},
        BadTimeCase{"t_fixed_not_boolean", R"({"optimize": true})", R"("t_fixed": "yes", )",
                    "vehicles[0].keyframes[1].t_fixed"},
        BadTimeCase{"total_too_short", R"({"optimize": true, "total": 1e-7})", "", "time.total"},
        BadTimeCase{"pinned_after_end", R"({"optimize": true, "total": 0.5})", R"("t_fixed": true, )",
                    "vehicles[0].keyframes[1].t_fixed"}),
    [](const testing::TestParamInfo<BadTimeCase>& info) { return info.param.name; });

}  // namespace
}  // namespace snapplan::planner

namespace snapplan::planner {
namespace {

// Yaw in the time objective (TimeOptimization::yaw_weight): the gradient of position cost +
// w_ψ × yaw cost matches central differences of the planner's own two costs, and optimising
// with the yaw counted keeps the turns gentler than position alone does (a figure eight whose
// heading turns by 6 rad and 1 rad in turn, with a time penalty: yaw cost 32.0 -> 17.4).
Problem turning_figure_eight(double yaw_weight) {
  std::vector<Keyframe> keyframes;
  const double yaws[] = {0.0, 6.0, 7.0, 13.0, 14.0, 20.0};
  for (int i = 0; i <= 5; ++i) {
    const double angle = 2.0 * std::numbers::pi * i / 5;
    keyframes.push_back(scenarios::point(1.2 * i, 2.0 * std::sin(angle), std::sin(2 * angle), 1.0));
    keyframes.back().fixed[3][0] = yaws[i];
  }
  keyframes[3].time += 0.9;  // an uneven first guess
  Problem problem = scenarios::with_rest_ends(keyframes);
  problem.yaw_wrap = false;
  problem.time.optimize = true;
  problem.time.time_penalty = 20.0;
  problem.time.yaw_weight = yaw_weight;
  return problem;
}

TEST(SegmentTimes, YawWeightedGradientMatchesCentralDifferences) {
  const Problem problem = turning_figure_eight(3.0);
  SegmentCostFunction f(problem.vehicles[0], 0, problem.basis, QpBackend::kAuto, {}, 3.0);
  const std::vector<double> T = durations_of(problem.vehicles[0]);
  const DurationGradient exact = f.evaluate(T);
  ASSERT_TRUE(exact.ok()) << exact.message;
  auto planned = [&](int i, double step) {
    Problem moved = problem;
    moved.time = {};
    auto& k = moved.vehicles[0].keyframes;
    for (size_t later = i + 1; later < k.size(); ++later) k[later].time += step;
    const Plan plan = plan_keyframes(moved);
    return plan.cost + 3.0 * plan.yaw_cost;
  };
  EXPECT_NEAR(exact.cost, planned(0, 0.0), 1e-10 * exact.cost);
  for (int i = 0; i < exact.gradient.size(); ++i) {
    const double h = 1e-5;
    const double expected = (planned(i, h) - planned(i, -h)) / (2 * h);
    EXPECT_NEAR(exact.gradient[i], expected, 1e-6 * (std::abs(expected) + 1e-3 * exact.cost)) << i;
  }
}

TEST(SegmentTimes, CountingYawKeepsTheTurnsGentler) {
  const Plan position_only = plan_keyframes(turning_figure_eight(0.0));
  const Plan with_yaw = plan_keyframes(turning_figure_eight(1.0));
  ASSERT_TRUE(position_only.ok()) << position_only.message;
  ASSERT_TRUE(with_yaw.ok()) << with_yaw.message;
  EXPECT_LT(with_yaw.yaw_cost, position_only.yaw_cost);
  // Each optimum is the better one for its own objective (both are local optima of smooth
  // problems started alike; checked, not assumed).
  EXPECT_LE(with_yaw.cost + with_yaw.yaw_cost + 20.0 * with_yaw.vehicles[0].end_time(),
            position_only.cost + position_only.yaw_cost + 20.0 * position_only.vehicles[0].end_time());
  EXPECT_LE(position_only.cost + 20.0 * position_only.vehicles[0].end_time(),
            with_yaw.cost + 20.0 * with_yaw.vehicles[0].end_time());
  EXPECT_EQ(with_yaw.vehicles[0].segment_times->yaw_weight, 1.0);
  std::printf(
      "figure eight, k_T = 20: yaw cost %g (position alone) -> %g (yaw counted); position cost %g -> %g\n",
      position_only.yaw_cost, with_yaw.yaw_cost, position_only.cost, with_yaw.cost);
}

}  // namespace
}  // namespace snapplan::planner
