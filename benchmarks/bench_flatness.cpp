// Cost of the differential-flatness map (thesis §2.3.2) per sample, with the plan
// evaluation it needs (σ up to snap and ψ̈ from the Legendre segments) and without it, and
// of what is built on it: the feasibility report (per segment and per second of plan),
// the minimal time scale, and the closed-loop flight check (per second flown).
#include "scenarios.h"
#include "snapplan/planner/analysis/feasibility.h"
#include "snapplan/planner/analysis/flatness.h"
#include "snapplan/planner/analysis/flight_simulator.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <optional>

namespace {

using namespace snapplan;
using namespace snapplan::planner;

// A weaving flight through `segments` + 1 keyframes 1 s apart, with yaw.
VehiclePlan weaving_plan(int segments = 10) {
  std::vector<Keyframe> keyframes;
  for (int i = 0; i <= segments; ++i) {
    keyframes.push_back(scenarios::point(1.0 * i, 1.0 * i, std::sin(0.9 * i), 1.0 + 0.3 * std::cos(1.7 * i)));
    keyframes.back().fixed[3][0] = 0.5 * std::sin(0.6 * i);
  }
  return plan_keyframes(scenarios::with_rest_ends(keyframes), {.feasibility = false}).vehicles.at(0);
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

// The report of a plan of range(0) one-second segments; the counters give the cost per
// segment (= per second of plan) and the flatness-map samples it took.
void BM_FeasibilityReport(benchmark::State& state) {
  const VehiclePlan plan = weaving_plan(static_cast<int>(state.range(0)));
  const VehicleModel model = vehicle_model("hummingbird");
  int samples = 0;
  for (auto _ : state) {
    const FeasibilityReport report = analyze_feasibility(plan, model);
    samples = report.samples;
    benchmark::DoNotOptimize(&report);
  }
  state.counters["samples"] = samples;
  state.counters["per_segment"] =
      benchmark::Counter(static_cast<double>(state.range(0)),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_MinimumTimeScale(benchmark::State& state) {
  const VehiclePlan plan = weaving_plan(static_cast<int>(state.range(0)));
  const VehicleModel model = vehicle_model("hummingbird");
  for (auto _ : state) {
    const std::optional<double> alpha = minimum_time_scale(plan, model);
    if (!alpha) state.SkipWithError("no feasible time scale");
    benchmark::DoNotOptimize(&alpha);
  }
}

// One flight of range(0) seconds at 1 kHz; per_second is the cost per second flown.
void BM_FlightSimulation(benchmark::State& state) {
  const VehiclePlan plan = weaving_plan(static_cast<int>(state.range(0)));
  const VehicleModel model = vehicle_model("hummingbird");
  for (auto _ : state) {
    const FlightResult flight = simulate_flight(plan, model);
    benchmark::DoNotOptimize(&flight);
  }
  state.counters["per_second"] =
      benchmark::Counter(static_cast<double>(state.range(0)),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_FlatnessMapOnly)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_PlanSampleAndFlatnessMap)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_FeasibilityReport)->Arg(2)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MinimumTimeScale)->Arg(2)->Arg(10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlightSimulation)->Arg(2)->Arg(10)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
