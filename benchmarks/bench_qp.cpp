// Our sparse dual active-set QP against Ipopt on inequality-constrained keyframe problems:
// the three-hoops case and random corridors of 5 to 500 segments.
// Argument 0 is the three hoops, N > 0 random corridors of N segments.
// - Plans (BM_Plan): the whole plan, refinement rounds included.
//   Ours must reproduce our reference plan's cost (1e-6); Ipopt's within 1e-2 of it, since
//   its interior solutions leave no row exactly binding and refinement, which looks for
//   binding rows, may stop a round earlier (a coarser, costlier restriction: the counter
//   `cost_ratio` says by how much).
// - One QP (BM_Qp): the first QP of the same problems (one
//   interval per corridor), built once; each solve must reach our optimum to 1e-6.
#include "scenarios.h"
#include "snapplan/planner/formulation/joint_position_qp.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <utility>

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
  const Plan reference = plan_keyframes(problem, {.backend = QpBackend::kActiveSet, .feasibility = false});
  if (!reference.ok()) {
    state.SkipWithError("reference plan failed");
    return;
  }
  const double tolerance = backend == QpBackend::kIpopt ? 1e-2 : 1e-6;
  double cost = reference.cost;
  for (auto _ : state) {
    const Plan plan = plan_keyframes(problem, {.backend = backend, .feasibility = false});
    cost = plan.cost;
    if (!plan.ok() || std::abs(plan.cost - reference.cost) > tolerance * reference.cost) {
      state.SkipWithError("a timed plan did not reproduce the reference optimum");
      break;
    }
    benchmark::DoNotOptimize(
        &plan);  // a pointer: GCC may corrupt a double lvalue through "+m,r" (benchmark 1.7)
  }
  state.counters["inequalities"] = reference.statistics.inequalities;
  state.counters["active"] = reference.statistics.active_constraints;
  state.counters["variables"] = reference.statistics.variables;
  state.counters["cost_ratio"] = cost / reference.cost;
}

// The first joint QP of a problem's only vehicle, solved by `backend` in the loop.
void time_one_qp(benchmark::State& state, const Problem& problem, QpBackend backend) {
  const Vehicle& vehicle = problem.vehicles[0];
  NondimensionalFrame frame(vehicle.keyframes);
  frame.share_position_scale();
  const JointPositionQp qp(vehicle, 0, problem.basis, frame);
  const snapplan::solvers::QpResult reference = qp.solve(QpBackend::kActiveSet);
  if (!reference.optimal()) {
    state.SkipWithError("reference solve failed");
    return;
  }
  for (auto _ : state) {
    const snapplan::solvers::QpResult result = qp.solve(backend);
    if (!result.optimal() ||
        std::abs(result.objective - reference.objective) > 1e-6 * std::abs(reference.objective)) {
      state.SkipWithError("a timed solve did not reach the reference optimum");
      break;
    }
    benchmark::DoNotOptimize(&result);
  }
  state.counters["inequalities"] = static_cast<double>(qp.qp().inequality_values.size());
  state.counters["active"] = static_cast<double>(reference.active_set.size());
  state.counters["variables"] = qp.qp().variables();
}

// Argument 0: the three hoops; N > 0: N segments of random corridors.
Problem problem_of(const benchmark::State& state) {
  return state.range(0) == 0 ? three_hoops() : random_corridors(static_cast<int>(state.range(0)));
}
void BM_Plan(benchmark::State& state, QpBackend backend) { time_backend(state, problem_of(state), backend); }
void BM_Qp(benchmark::State& state, QpBackend backend) { time_one_qp(state, problem_of(state), backend); }

// Per size ours, then Ipopt's: alternatives side by side in one run.
void register_all() {
  for (int size : {0, 5, 10, 20, 40, 100, 500}) {
    for (auto [name, backend] :
         {std::pair{"active_set", QpBackend::kActiveSet}, {"ipopt", QpBackend::kIpopt}}) {
      benchmark::RegisterBenchmark((std::string("BM_Plan/") + name).c_str(), BM_Plan, backend)
          ->Arg(size)
          ->Unit(benchmark::kMillisecond);
      if (size == 0 || size == 5 || size == 20 || size == 100 || size == 500)
        benchmark::RegisterBenchmark((std::string("BM_Qp/") + name).c_str(), BM_Qp, backend)
            ->Arg(size)
            ->Unit(benchmark::kMillisecond);
    }
  }
}
const bool registered = (register_all(), true);

}  // namespace

BENCHMARK_MAIN();
