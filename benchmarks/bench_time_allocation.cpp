// Waypoints without times (time_allocation.h): the times allocated from the limits and the
// plan made as fast as they allow (fastest_durations), then with segment-time optimisation
// too — against planning the same waypoints at given times (the result's own) under the same
// limits, for 10 and 100 waypoints.
//
// Problem: waypoints weaving in y and z with uneven spacing (0.5, 0.5, 2 m, …), rest at both
// ends, interior velocities and accelerations free, n_p = 10, limits 2 m/s and 3 m/s² (norms,
// continuous guarantee). Counters: the plan's end time and cost, so the three are compared
// on what they give, not only on what they take.
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/problem_builder.h"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace snapplan;
using namespace snapplan::planner;

// Every keyframe but the first as a waypoint (allocated times), or at `times` when given.
Problem waypoints(int count, const std::vector<double>& times = {}) {
  ProblemBuilder builder;
  VehicleBuilder& quad = builder.vehicle("quad");
  MotionLimits limits;
  limits.speed = 2.0;
  limits.acceleration = 3.0;
  quad.limits(limits);
  double x = 0.0;
  for (int i = 0; i < count; ++i) {
    const Vector3Values position{x, std::sin(0.9 * i), 1.0 + 0.3 * std::cos(1.7 * i)};
    if (i == 0)
      quad.keyframe(0.0, position);
    else if (times.empty())
      quad.waypoint(position);
    else
      quad.keyframe(times[i], position);
    if (i > 0 && i + 1 < count) quad.velocity({kFree, kFree, kFree}).acceleration({kFree, kFree, kFree});
    x += i % 3 == 2 ? 2.0 : 0.5;
  }
  return builder.build();
}

void report(benchmark::State& state, const Plan& plan) {
  if (!plan.ok()) {
    state.SkipWithError(plan.message.c_str());
    return;
  }
  state.counters["end_time_s"] = plan.vehicles[0].end_time();
  state.counters["cost"] = plan.cost;
  state.counters["excess"] = plan.vehicles[0].constraint_violation.motion_limit.value_or(0.0);
}

PlanOptions options() {
  PlanOptions o;
  o.feasibility = false;  // the report is the same for all three; measured elsewhere
  return o;
}

void BM_AllocatedFastest(benchmark::State& state) {
  const Problem problem = waypoints(static_cast<int>(state.range(0)));
  Plan plan;
  for (auto _ : state) plan = plan_keyframes(problem, options());
  report(state, plan);
}

void BM_AllocatedFastestOptimized(benchmark::State& state) {
  Problem problem = waypoints(static_cast<int>(state.range(0)));
  problem.time.optimize = true;
  Plan plan;
  for (auto _ : state) plan = plan_keyframes(problem, options());
  report(state, plan);
}

// The allocated-and-fastest plan's own times, given.
void BM_GivenTimes(benchmark::State& state) {
  const Plan fastest = plan_keyframes(waypoints(static_cast<int>(state.range(0))), options());
  if (!fastest.ok()) {
    state.SkipWithError(fastest.message.c_str());
    return;
  }
  const std::vector<double>& knots = fastest.vehicles[0].axes[0].knots();
  const Problem problem = waypoints(static_cast<int>(state.range(0)), knots);
  Plan plan;
  for (auto _ : state) plan = plan_keyframes(problem, options());
  report(state, plan);
}

BENCHMARK(BM_GivenTimes)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AllocatedFastest)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AllocatedFastestOptimized)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
