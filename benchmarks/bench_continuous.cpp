// Continuous-time inequality rows (Guarantee::kContinuous) against the thesis's samples
// (kSamples) on the corridor scenes: Fig. 6.1, the three hoops (fixed and optimised times)
// and a 20-segment random corridor chain (the scaling suite's). Each pair runs interleaved
// in one binary; counters: the cost, the worst excess found densely (400 points per
// segment: 0 means none found), refinement rounds and sub-intervals.
//
// And collision.guarantee on the obstacle scenes: Fig. 7.2(b)'s four boxes, the wall and
// pillar example, and the forest of 300 pillars (tests/support/problems/forest.json, with a
// 10 s search limit), each with a face per interval: samples (the steps and refinement times)
// against continuous (the control points). The forest's 150 steps per segment are what the
// samples need there; continuous holds the whole path with far fewer, and plans it with 30
// (a 5× smaller search). Counters: the cost, the FCL clearance and the certified clearance
// (m), collision (1: the plan clips an obstacle), nodes.
#include "scenarios.h"
#include "snapplan/bench/scaling.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

namespace {

using namespace snapplan::planner;

Problem scene(int index) {
  switch (index) {
    case 0:
      return snapplan::scenarios::figure_6_1();
    case 1:
      return snapplan::scenarios::three_hoops();
    case 2: {
      Problem problem = snapplan::scenarios::three_hoops();
      problem.time.optimize = true;
      return problem;
    }
    default:
      return read_problem_text(snapplan::bench::corridor_chain_text(20, 1)).problem.value();
  }
}

void BM_Corridors(benchmark::State& state, Guarantee guarantee) {
  Problem problem = scene(static_cast<int>(state.range(0)));
  for (Corridor& c : problem.vehicles[0].corridors) c.guarantee = guarantee;
  Plan plan;
  for (auto _ : state) {
    plan = plan_keyframes(problem, {.feasibility = false});
    if (!plan.ok()) {
      state.SkipWithError(plan.message.c_str());
      return;
    }
    benchmark::DoNotOptimize(&plan);
  }
  const VehiclePlan& vehicle = plan.vehicles[0];
  state.counters["cost"] = plan.cost;
  state.counters["excess_m"] = vehicle.constraint_violation.corridor.value_or(0.0);
  state.counters["rows"] = plan.statistics.inequalities;
  if (vehicle.continuous) {
    state.counters["rounds"] = vehicle.continuous->rounds;
    state.counters["intervals"] = vehicle.continuous->intervals;
  }
}
void BM_Samples(benchmark::State& state) { BM_Corridors(state, Guarantee::kSamples); }
void BM_Continuous(benchmark::State& state) { BM_Corridors(state, Guarantee::kContinuous); }

Problem obstacle_scene(int index, Guarantee guarantee) {
  switch (index) {
    case 0:
      return snapplan::scenarios::four_obstacles();
    case 1:
      return read_problem_file(SNAPPLAN_EXAMPLES_DIR "/obstacles_wall_and_pillar.json").problem.value();
    default: {
      Problem forest = read_problem_file(SNAPPLAN_PROBLEMS_DIR "/forest.json").problem.value();
      forest.collision.per_interval = true;
      forest.collision.refine_points = CollisionOptions{}.refine_points;
      forest.collision.time_limit_s = 10.0;
      if (guarantee == Guarantee::kContinuous) forest.collision.steps_per_segment = 30;
      return forest;
    }
  }
}

void BM_Obstacles(benchmark::State& state, Guarantee guarantee) {
  Problem problem = obstacle_scene(static_cast<int>(state.range(0)), guarantee);
  problem.collision.guarantee = guarantee;
  Plan plan;
  for (auto _ : state) {
    plan = plan_keyframes(problem, {.feasibility = false});
    if (plan.vehicles.empty() || !plan.vehicles[0].clearance) {  // a collision is a result here
      state.SkipWithError(plan.message.c_str());
      return;
    }
    benchmark::DoNotOptimize(&plan);
  }
  const VehiclePlan& vehicle = plan.vehicles[0];
  state.counters["cost"] = plan.cost;
  state.counters["clearance_m"] = vehicle.clearance->clearance;
  state.counters["certified_m"] = vehicle.clearance->certified;
  state.counters["collision"] = vehicle.clearance->collision;
  state.counters["nodes"] = static_cast<double>(vehicle.obstacle_search->nodes);
  state.SetLabel(std::string(to_string(plan.status)));
}
void BM_ObstaclesSamples(benchmark::State& state) { BM_Obstacles(state, Guarantee::kSamples); }
void BM_ObstaclesContinuous(benchmark::State& state) { BM_Obstacles(state, Guarantee::kContinuous); }

}  // namespace

// Interleaved: each scene's two guarantees run one after the other.
BENCHMARK(BM_Samples)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Continuous)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Samples)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Continuous)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Samples)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Continuous)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Samples)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Continuous)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObstaclesSamples)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObstaclesContinuous)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObstaclesSamples)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObstaclesContinuous)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObstaclesSamples)->Arg(2)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObstaclesContinuous)->Arg(2)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
