// Solve time of the unconstrained 3-D + yaw keyframe problem against the number of
// segments (foundation issue): n_p = 10, fixed times, rest at both ends, free interior.
//
// Every timed solve is checked: it must be optimal and reproduce the cost of a reference
// solve whose keyframes were verified, so a broken solver cannot post a fast time.
#include "snapplan/planner/formulation/min_snap_problem.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

namespace {

using namespace snapplan::planner;

constexpr int kSegmentCounts[] = {2, 5, 10, 20, 50, 100, 200, 500, 1000};

Problem random_problem(int segments) {
  std::mt19937 rng(static_cast<unsigned>(segments));
  std::uniform_real_distribution<double> position(-10.0, 10.0), duration(0.5, 2.0), yaw(-3.0, 3.0);
  Problem problem;
  Vehicle vehicle;
  vehicle.id = "quad";
  double t = 0.0;
  for (int i = 0; i <= segments; ++i) {
    Keyframe keyframe;
    keyframe.time = t;
    for (int axis = 0; axis < 3; ++axis) keyframe.fixed[axis][0] = position(rng);
    keyframe.fixed[3][0] = yaw(rng);
    if (i == 0 || i == segments) {
      for (int axis = 0; axis < 3; ++axis)
        for (int order = 1; order < problem.basis.minimize_derivative; ++order)
          keyframe.fixed[axis][order] = 0.0;
      keyframe.fixed[3][1] = 0.0;
    }
    vehicle.keyframes.push_back(keyframe);
    t += duration(rng);
  }
  problem.vehicles.push_back(vehicle);
  return problem;
}

// Keyframe positions hit to 1e-8 m (positions are up to 10 m).
bool keyframes_hit(const Problem& problem, const Plan& plan) {
  const auto& keyframes = problem.vehicles[0].keyframes;
  for (const Keyframe& keyframe : keyframes)
    for (int axis = 0; axis < kAxisCount; ++axis)
      if (std::abs(plan.vehicles[0].axes[axis].evaluate(keyframe.time) - *keyframe.fixed[axis][0]) > 1e-8)
        return false;
  return true;
}

// Times `plan_once(problem)` on the problem with state.range(0) segments; every timed plan
// must reproduce the cost of a reference plan whose keyframes were verified.
template <typename PlanOnce>
void time_plans(benchmark::State& state, PlanOnce plan_once) {
  const Problem problem = random_problem(static_cast<int>(state.range(0)));
  const Plan reference = plan_keyframes(problem);
  if (!reference.ok() || !keyframes_hit(problem, reference)) {
    state.SkipWithError("reference solve failed its check");
    return;
  }
  for (auto _ : state) {
    const Plan plan = plan_once(problem);
    if (!plan.ok() || std::abs(plan.cost - reference.cost) > 1e-9 * reference.cost) {
      state.SkipWithError("a timed solve did not reproduce the verified optimum");
      break;
    }
    benchmark::DoNotOptimize(
        &plan);  // a pointer: GCC may corrupt a double lvalue through "+m,r" (benchmark 1.7)
  }
  state.counters["segments"] = static_cast<double>(state.range(0));
  state.counters["variables"] = reference.statistics.variables;
  state.counters["refinement_steps"] = reference.statistics.refinement_steps;
  state.counters["us_per_segment"] =
      benchmark::Counter(static_cast<double>(state.range(0)) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// A one-off plan: fresh solvers, symbolic analysis and buffers every time.
void BM_PlanKeyframes(benchmark::State& state) {
  time_plans(state, [](const Problem& problem) { return plan_keyframes(problem, {.feasibility = false}); });
}

// One KeyframePlanner kept across iterations: re-planning an unchanged structure (new
// keyframe values would cost the same) reuses analyses and buffers; solutions are not
// reused, so every iteration solves.
void BM_ReplanKeyframes(benchmark::State& state) {
  KeyframePlanner planner(
      {.reuse_solutions = false, .feasibility = false});  // re-solve every time (no fast path)
  time_plans(state, [&planner](const Problem& problem) { return planner.plan(problem); });
}

void segment_grid(benchmark::internal::Benchmark* benchmark) {
  for (int segments : kSegmentCounts) benchmark->Arg(segments);
  benchmark->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_PlanKeyframes)->Apply(segment_grid);
BENCHMARK(BM_ReplanKeyframes)->Apply(segment_grid);

// The KKT solve alone for the three position axes of the same problems (nondimensional,
// one factorisation, three right-hand sides), with the symbolic analysis reused from the
// previous iteration: what a re-plan of an unchanged structure pays in the solver.
void BM_PositionKktSolveWarm(benchmark::State& state) {
  const int segments = static_cast<int>(state.range(0));
  const Problem problem = random_problem(segments);
  const auto& keyframes = problem.vehicles[0].keyframes;
  std::vector<double> durations;
  for (int w = 0; w < segments; ++w)
    durations.push_back(2.0 * (keyframes[w + 1].time - keyframes[w].time) /
                        (keyframes.back().time / segments));
  const MinSnapProblem qp(LegendreBasis::get(10, 4), durations, fixed_pattern(keyframes, 0));
  Eigen::MatrixXd values(qp.constraint_count(), 3);
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<FixedValues> fixed;
    for (const Keyframe& keyframe : keyframes) fixed.push_back(keyframe.fixed[axis]);
    values.col(axis) = qp.constraint_values(fixed);
  }
  const Eigen::MatrixXd costs = Eigen::MatrixXd::Zero(qp.variable_count(), 3);
  snapplan::solvers::EqualityQpSolver solver({.ordering = snapplan::solvers::KktOrdering::kBanded});
  solver.solve(qp.hessian(), qp.constraint_matrix(), costs, values);
  for (auto _ : state) {
    const auto result = solver.solve(qp.hessian(), qp.constraint_matrix(), costs, values);
    if (!result.optimal() || !result.reused_analysis) {
      state.SkipWithError("solve failed or did not reuse its analysis");
      break;
    }
    benchmark::DoNotOptimize(result.primal.data());
  }
  state.counters["segments"] = segments;
}

BENCHMARK(BM_PositionKktSolveWarm)->Apply(segment_grid);

}  // namespace

BENCHMARK_MAIN();
