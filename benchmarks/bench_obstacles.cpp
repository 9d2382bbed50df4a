// The obstacle search (thesis §7.2.3–7.2.4, §7.3.3): our branch and bound on the Fig. 7.2-like
// scene of scenarios.h (four boxes, n_p = 15, n_k = 24, 32, 48: with 16 steps the optimum clips a box between
// steps), with its design choices switched one at a time — node QPs from scratch instead of from the parent's
// active set, first- instead of most-violated branching, every (obstacle, step) pair from the start instead
// of lazily. Counters: nodes, QP iterations (active-set changes), pairs used, and the proof time T_opt; every
// run is checked to be optimal with the same cost.
#include "scenarios.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace snapplan::planner;

void plan_around(benchmark::State& state, PlanOptions options) {
  const Problem problem = snapplan::scenarios::four_obstacles(static_cast<int>(state.range(0)));
  options.feasibility = false;
  const Plan reference = plan_keyframes(problem, {.feasibility = false});
  const ObstacleSearch* search = nullptr;
  Plan plan;
  for (auto _ : state) {
    plan = plan_keyframes(problem, options);
    if (plan.status != PlanStatus::kOptimal || std::abs(plan.cost - reference.cost) > 1e-6 * reference.cost) {
      state.SkipWithError("not the optimum");
      break;
    }
    benchmark::DoNotOptimize(&plan);
  }
  if (plan.vehicles.empty()) return;
  search = &*plan.vehicles[0].obstacle_search;
  state.counters["nodes"] = static_cast<double>(search->nodes);
  state.counters["qp_iterations"] = static_cast<double>(search->qp_iterations);
  state.counters["iterations_per_node"] =
      static_cast<double>(search->qp_iterations) / static_cast<double>(search->nodes);
  state.counters["pairs_used"] = search->disjunctions_used;
  state.counters["pairs"] = search->disjunctions;
  state.counters["T1_ms"] = 1e3 * search->time_to_first_s;
  state.counters["Topt_ms"] = 1e3 * search->time_to_optimal_s;
  state.counters["cost"] = plan.cost;
}

void BM_FourObstacles(benchmark::State& state) { plan_around(state, {}); }
void BM_FourObstaclesColdNodes(benchmark::State& state) { plan_around(state, {.warm_start_nodes = false}); }
void BM_FourObstaclesFirstViolated(benchmark::State& state) {
  plan_around(state, {.branching = snapplan::solvers::BranchingRule::kFirstViolated});
}
void BM_FourObstaclesAllPairs(benchmark::State& state) { plan_around(state, {.lazy_obstacle_pairs = false}); }

}  // namespace

BENCHMARK(BM_FourObstacles)->Arg(24)->Arg(32)->Arg(48)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FourObstaclesColdNodes)->Arg(24)->Arg(32)->Arg(48)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FourObstaclesFirstViolated)->Arg(24)->Arg(32)->Arg(48)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FourObstaclesAllPairs)->Arg(24)->Arg(32)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
