// Segment-time optimisation (§6.2.1, (6.6)) to convergence, per method, for 5, 10, 20 and
// 50 segments: QP solves, iterations and wall time. And the price of the exact gradient:
// one cost-and-gradient evaluation against one plain plan of the same problem.
//
// Problem: waypoints with uneven spacing (0.5 m, 0.5 m, 2 m, …, weaving in y and z) at
// uniform 1 s times — a poor initial split, as in Fig. 6.2 — rest at both ends, n_p = 10.
// Every run is checked: optimiser converged and the final cost below the initial one.
#include "scenarios.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/segment_times.h"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace snapplan;
using namespace snapplan::planner;

Problem uneven_waypoints(int segments) {
  std::vector<Keyframe> keyframes;
  double x = 0.0;
  for (int i = 0; i <= segments; ++i) {
    keyframes.push_back(scenarios::point(1.0 * i, x, std::sin(0.9 * i), 1.0 + 0.3 * std::cos(1.7 * i)));
    x += i % 3 == 2 ? 2.0 : 0.5;
  }
  return scenarios::with_rest_ends(keyframes);
}

void optimise(benchmark::State& state, SegmentTimeMethod method) {
  const Problem problem = uneven_waypoints(static_cast<int>(state.range(0)));
  SegmentTimeOutcome outcome;
  for (auto _ : state) {
    // Steepest descent is slow on long problems (its rate depends on the conditioning of
    // ∇²f): allow it iterations enough to converge.
    outcome = optimize_segment_times(problem.vehicles[0], 0, problem.basis,
                                     {.method = method, .max_iterations = 20000});
    benchmark::DoNotOptimize(
        &outcome);  // a pointer: GCC may corrupt a double lvalue through "+m,r" (benchmark 1.7)
  }
  if (!outcome.ok() || !outcome.result.converged || !(outcome.result.cost < outcome.result.initial_cost)) {
    state.SkipWithError(("did not converge to a lower cost: " + outcome.message + ", iterations " +
                         std::to_string(outcome.result.iterations) + ", cost " +
                         std::to_string(outcome.result.cost) + " from " +
                         std::to_string(outcome.result.initial_cost))
                            .c_str());
    return;
  }
  state.counters["solves"] = outcome.result.solves;
  state.counters["iterations"] = outcome.result.iterations;
  state.counters["initial_cost"] = outcome.result.initial_cost;
  state.counters["final_cost"] = outcome.result.cost;
}

void BM_FiniteDifference(benchmark::State& state) { optimise(state, SegmentTimeMethod::kFiniteDifference); }
void BM_Gradient(benchmark::State& state) { optimise(state, SegmentTimeMethod::kGradient); }
void BM_Lbfgs(benchmark::State& state) { optimise(state, SegmentTimeMethod::kLbfgs); }
void BM_Nlopt(benchmark::State& state) { optimise(state, SegmentTimeMethod::kNlopt); }

// One cost with its exact gradient (SegmentCostFunction, solver analysis kept) …
void BM_CostAndGradient(benchmark::State& state) {
  const Problem problem = uneven_waypoints(static_cast<int>(state.range(0)));
  std::vector<double> durations(problem.vehicles[0].keyframes.size() - 1, 1.0);
  SegmentCostFunction f(problem.vehicles[0], 0, problem.basis);
  for (auto _ : state) benchmark::DoNotOptimize(f.evaluate(durations).gradient.data());
}
// … against one plan of the same problem (re-planning: analysis kept, no solution cache).
void BM_PlanOnce(benchmark::State& state) {
  const Problem problem = uneven_waypoints(static_cast<int>(state.range(0)));
  KeyframePlanner planner({.reuse_solutions = false, .feasibility = false});
  for (auto _ : state) benchmark::DoNotOptimize(planner.plan(problem).cost);
}

}  // namespace

BENCHMARK(BM_FiniteDifference)->Arg(5)->Arg(10)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Gradient)->Arg(5)->Arg(10)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Lbfgs)->Arg(5)->Arg(10)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Nlopt)->Arg(5)->Arg(10)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CostAndGradient)->Arg(10)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlanOnce)->Arg(10)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
