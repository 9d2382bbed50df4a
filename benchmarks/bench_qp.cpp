// Our dual active-set QP against Ipopt on the inequality-constrained keyframe problems of
// the QP issue: the three-hoops case and random corridor problems of 5, 10 and 20 segments.
// Every timed plan must be optimal and reproduce the cost of a reference solve.
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

namespace {

using namespace snapplan::planner;

Keyframe point(double t, double x, double y, double z) {
  Keyframe k;
  k.time = t;
  k.fixed[0][0] = x;
  k.fixed[1][0] = y;
  k.fixed[2][0] = z;
  k.fixed[3][0] = 0.0;
  return k;
}

Problem with_rest_ends(std::vector<Keyframe> keyframes) {
  for (Keyframe* k : {&keyframes.front(), &keyframes.back()}) {
    for (int a = 0; a < 3; ++a)
      for (int order = 1; order <= 3; ++order) k->fixed[a][order] = 0.0;
    k->fixed[3][1] = 0.0;
  }
  Problem problem;
  Vehicle vehicle;
  vehicle.id = "quad";
  vehicle.keyframes = std::move(keyframes);
  problem.vehicles.push_back(std::move(vehicle));
  return problem;
}

// Thesis §6.3.1 in spirit: 0.25 m either side of three gaps, 1 cm corridors through them.
Problem three_hoops() {
  const double gaps[3][3] = {{1.0, 0.0, 1.0}, {2.0, 1.0, 1.5}, {3.0, 0.0, 1.0}};
  std::vector<Keyframe> keyframes = {point(0, 0, 0, 1)};
  double t = 0.0;
  for (const auto& gap : gaps) {
    keyframes.push_back(point(t += 1.0, gap[0] - 0.25, gap[1], gap[2]));
    keyframes.push_back(point(t += 0.5, gap[0] + 0.25, gap[1], gap[2]));
  }
  keyframes.push_back(point(t += 1.0, 4, 0, 1));
  Problem problem = with_rest_ends(keyframes);
  for (int w = 0; w < 7; ++w) problem.vehicles[0].corridors.push_back({w, w % 2 == 1 ? 0.01 : 1.0, 8});
  return problem;
}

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
    const Plan plan = plan_keyframes(problem, {.backend = backend});
    if (!plan.ok() || std::abs(plan.cost - reference.cost) > 1e-6 * reference.cost) {
      state.SkipWithError("a timed plan did not reproduce the reference optimum");
      break;
    }
    benchmark::DoNotOptimize(plan.cost);
  }
  state.counters["inequalities"] = reference.statistics.inequalities;
  state.counters["active"] = reference.statistics.active_constraints;
  state.counters["variables"] = reference.statistics.variables;
}

void BM_ThreeHoopsActiveSet(benchmark::State& state) { time_backend(state, three_hoops(), QpBackend::kActiveSet); }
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
