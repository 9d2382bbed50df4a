// The fixed-terminal-time manoeuvre (thesis §6.2.2, §6.3.2: 1.6 m forward, 0.6 m down in
// 0.9 s from rest, final y velocity zero, the rest free) re-planned towards a new goal every iteration:
// the spatial-scaling fast path (a mapped nondimensional solution) against solving again.
// Each iteration's plan is checked to end at its goal.
#include "scenarios.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace snapplan::planner;

void replan_towards_moving_goal(benchmark::State& state, bool reuse) {
  KeyframePlanner planner({.reuse_solutions = reuse, .feasibility = false});  // the solve alone
  int i = 0;
  for (auto _ : state) {
    const double goal_x = 1.6 + 0.001 * (i % 1000), goal_z = 0.4 - 0.0005 * (i % 700);
    ++i;
    const Plan plan = planner.plan(snapplan::scenarios::thrown_hoop(goal_x, 0.0, goal_z));
    if (!plan.ok() || std::abs(plan.vehicles[0].axes[0].evaluate(0.9) - goal_x) > 1e-9 ||
        std::abs(plan.vehicles[0].axes[2].evaluate(0.9) - goal_z) > 1e-9) {
      state.SkipWithError("a plan missed its goal");
      break;
    }
    benchmark::DoNotOptimize(
        &plan);  // a pointer: GCC may corrupt a double lvalue through "+m,r" (benchmark 1.7)
  }
}

void BM_FixedTerminalTimeSpatialScaling(benchmark::State& state) { replan_towards_moving_goal(state, true); }
void BM_FixedTerminalTimeResolve(benchmark::State& state) { replan_towards_moving_goal(state, false); }

BENCHMARK(BM_FixedTerminalTimeSpatialScaling)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FixedTerminalTimeResolve)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
