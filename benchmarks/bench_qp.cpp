// Our dual active-set QP against Ipopt on the inequality-constrained keyframe problems of
// the QP issue: the three-hoops case and random corridor problems of 5, 10 and 20 segments.
// Every timed plan must be optimal and reproduce the cost of a reference solve.
#include "scenarios.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

namespace {

using namespace snapplan::planner;

using snapplan::scenarios::point;
using snapplan::scenarios::three_hoops;
using snapplan::scenarios::with_rest_ends;

// A random walk of keyframes with a 0.1 m corridor on every second segment.
Problem random_corridors(int segments) {
  std::mt19937 rng(static_cast<unsigned>(segments));
  std::uniform_real_distribution<double> step(-1.0, 1.0);
  std::vector<Keyframe> keyframes;
  double x = 0, y = 0, z = 1;
  for (int i = 0; i <= segments; ++i) {
    keyframes.push_back(point(1.0 * i, x, y, z));
    x += 1.0 + 0.5 * step(rng);
    y += step(rng);
    z += 0.3 * step(rng);
  }
  Problem problem = with_rest_ends(keyframes);
  for (int w = 0; w < segments; w += 2) problem.vehicles[0].corridors.push_back({w, 0.1, 8});
  return problem;
}

void time_backend(benchmark::State& state, const Problem& problem, QpBackend backend) {
  const Plan reference = plan_keyframes(problem);
  if (!reference.ok()) {
    state.SkipWithError("reference plan failed");
    return;
  }
  for (auto _ : state) {
    const Plan plan = plan_keyframes(problem, {.backend = backend, .feasibility = false});
    if (!plan.ok() || std::abs(plan.cost - reference.cost) > 1e-6 * reference.cost) {
      state.SkipWithError("a timed plan did not reproduce the reference optimum");
      break;
    }
    benchmark::DoNotOptimize(
        &plan);  // a pointer: GCC may corrupt a double lvalue through "+m,r" (benchmark 1.7)
  }
  state.counters["inequalities"] = reference.statistics.inequalities;
  state.counters["active"] = reference.statistics.active_constraints;
  state.counters["variables"] = reference.statistics.variables;
}

void BM_ThreeHoopsActiveSet(benchmark::State& state) {
  time_backend(state, three_hoops(), QpBackend::kActiveSet);
}
void BM_ThreeHoopsIpopt(benchmark::State& state) { time_backend(state, three_hoops(), QpBackend::kIpopt); }
void BM_RandomCorridorsActiveSet(benchmark::State& state) {
  time_backend(state, random_corridors(static_cast<int>(state.range(0))), QpBackend::kActiveSet);
}
void BM_RandomCorridorsIpopt(benchmark::State& state) {
  time_backend(state, random_corridors(static_cast<int>(state.range(0))), QpBackend::kIpopt);
}

BENCHMARK(BM_ThreeHoopsActiveSet)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ThreeHoopsIpopt)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RandomCorridorsActiveSet)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RandomCorridorsIpopt)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
