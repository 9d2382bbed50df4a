// Teams (thesis §7.3, Table 7.1): our branch and bound on the Table 7.1 rows of the thesis
// suite (benchmarks/suites/thesis: Fig. 7.2(b), 7.5, 7.3, 7.7(a), 7.7(b)), each with our default formulation
// (one face per interval between steps, 2 refinement times) and with the thesis's (one face
// per step): T1, T_opt, nodes and n_b beside the CPLEX figures of Table 7.1 (a 2012 laptop).
// Then random swaps of 2–6 Hummingbirds past a pillar in the middle (the scaling suite's team
// family, benchmarks/runner/include/snapplan/bench/scaling.h), to show how T1 and
// T_opt grow with n_q. Every run is checked to have a plan (optimal, or its gap reported;
// counter collision = 1 where the FCL check found it clipping between the steps).
#include "snapplan/bench/scaling.h"
#include "snapplan/bench/suite.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <vector>

namespace {

using namespace snapplan::planner;

// The Table 7.1 rows of the shipped thesis suite (benchmarks/suites/thesis): the cases with
// the thesis's T_opt, with its numbers.
const std::vector<snapplan::bench::BenchCase>& table_7_1() {
  static const std::vector<snapplan::bench::BenchCase> rows = [] {
    std::vector<snapplan::bench::BenchCase> cases;
    for (snapplan::bench::BenchCase& c : snapplan::bench::load_suite({"thesis"}).cases)
      if (c.thesis.t_opt_s && c.problem) cases.push_back(std::move(c));
    return cases;
  }();
  return rows;
}

void report(benchmark::State& state, const Plan& plan) {
  const ObstacleSearch* search = plan.team && plan.team->search ? &*plan.team->search
                                 : !plan.vehicles.empty()       ? &*plan.vehicles[0].obstacle_search
                                                                : nullptr;
  if (!search) return;
  state.counters["T1_ms"] = 1e3 * search->time_to_first_s;
  state.counters["Topt_ms"] = 1e3 * search->time_to_optimal_s;
  state.counters["search_ms"] = 1e3 * search->time_s;
  state.counters["nodes"] = static_cast<double>(search->nodes);
  state.counters["n_b"] = search->n_b;
  state.counters["gap"] = search->gap;
  state.counters["cost"] = search->cost;
}

void run(benchmark::State& state, const Problem& problem) {
  Plan plan;
  for (auto _ : state) {
    plan = plan_keyframes(problem, {.feasibility = false});
    if (!plan.ok() && plan.status != PlanStatus::kCollision) {
      state.SkipWithError(plan.message.c_str());
      return;
    }
    benchmark::DoNotOptimize(&plan);
  }
  report(state, plan);
  state.counters["collision"] = plan.status == PlanStatus::kCollision;  // clipped between the steps
}

void BM_Table71(benchmark::State& state, bool per_interval) {
  const snapplan::bench::BenchCase& row = table_7_1().at(static_cast<size_t>(state.range(0)));
  Problem problem = *row.problem;
  if (!per_interval) {
    problem.collision.per_interval = false;
    problem.collision.refine_points = 0;
  }
  state.SetLabel(row.name);
  run(state, problem);
  state.counters["thesis_n_b"] = row.thesis.n_b.value_or(0.0);
  state.counters["thesis_T1_ms"] = 1e3 * row.thesis.t1_s.value_or(0.0);
  state.counters["thesis_Topt_ms"] = 1e3 * row.thesis.t_opt_s.value_or(0.0);
}
void BM_Table71PerInterval(benchmark::State& state) { BM_Table71(state, true); }
void BM_Table71PerStep(benchmark::State& state) { BM_Table71(state, false); }

// n_q Hummingbirds on a 2 m circle (seeded jitter) fly to the opposite point in 6 s, past a
// 0.4 m box at the centre: every pair conflicts.
void BM_RandomSwaps(benchmark::State& state) {
  run(state, read_problem_text(snapplan::bench::team_swap_text(static_cast<int>(state.range(0)), 11))
                 .problem.value());
}

}  // namespace

BENCHMARK(BM_Table71PerInterval)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Table71PerStep)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RandomSwaps)->DenseRange(2, 6)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
