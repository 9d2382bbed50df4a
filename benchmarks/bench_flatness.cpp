// Cost of the differential-flatness map (thesis §2.3.2) per sample, with the plan
// evaluation it needs (σ up to snap and ψ̈ from the Legendre segments) and without it —
// the unit cost of the feasibility report and the flight check to come.
#include "scenarios.h"
#include "snapplan/planner/flatness.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace snapplan;
using namespace snapplan::planner;

VehiclePlan weaving_plan() {
  std::vector<Keyframe> keyframes;
  for (int i = 0; i <= 10; ++i) {
    keyframes.push_back(scenarios::point(1.0 * i, 1.0 * i, std::sin(0.9 * i), 1.0 + 0.3 * std::cos(1.7 * i)));
    keyframes.back().fixed[3][0] = 0.5 * std::sin(0.6 * i);
  }
  return plan_keyframes(scenarios::with_rest_ends(keyframes)).vehicles.at(0);
}

void BM_FlatnessMapOnly(benchmark::State& state) {
  const VehiclePlan plan = weaving_plan();
  const FlatnessMap map(vehicle_model("hummingbird"));
  const FlatOutputs sigma = flat_outputs(plan, 3.3);
  FlatState last = map(sigma);
  for (auto _ : state) {
    last = map(sigma, &last);
    benchmark::DoNotOptimize(&last);
  }
}

void BM_PlanSampleAndFlatnessMap(benchmark::State& state) {
  const VehiclePlan plan = weaving_plan();
  const FlatnessMap map(vehicle_model("hummingbird"));
  FlatState last = map(flat_outputs(plan, 0.0));
  double t = 0.0;
  for (auto _ : state) {
    t = t + 0.001 < plan.end_time() ? t + 0.001 : 0.0;
    last = map(flat_outputs(plan, t), &last);
    benchmark::DoNotOptimize(&last);
  }
}

}  // namespace

BENCHMARK(BM_FlatnessMapOnly)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_PlanSampleAndFlatnessMap)->Unit(benchmark::kNanosecond);
BENCHMARK_MAIN();
