// Solve time of the unconstrained 3-D + yaw keyframe problem against the number of
// segments (foundation issue): n_p = 10, fixed times, rest at both ends, free interior.
//
// Every timed solve is checked: it must be optimal and reproduce the cost of a reference
// solve whose keyframes were verified, so a broken solver cannot post a fast time.
#include "snapplan/planner/formulation/min_snap_chain.h"
#include "snapplan/planner/formulation/min_snap_problem.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>

namespace {

using namespace snapplan::planner;

constexpr int kSegmentCounts[] = {2, 5, 10, 20, 50, 100, 200, 500, 1000};

Problem random_problem(int segments) {
  std::mt19937 rng(static_cast<unsigned>(segments));
  std::uniform_real_distribution<double> position(-10.0, 10.0), duration(0.5, 2.0), turn(-1.0, 1.0);
  Problem problem;
  Vehicle vehicle;
  vehicle.id = "quad";
  double t = 0.0, yaw = 0.0;
  for (int i = 0; i <= segments; ++i) {
    Keyframe keyframe;
    keyframe.time = t;
    for (int axis = 0; axis < 3; ++axis) keyframe.fixed[axis][0] = position(rng);
    yaw += turn(rng);  // a heading walk: no yaw is unwrapped, so no notes are written
    keyframe.fixed[3][0] = yaw;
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

// Keyframe positions hit to 1e-8 m (positions are up to 10 m), and yaws to 1e-8 rad up to
// whole turns (given yaws are unwrapped to the nearest turn, yaw.h).
bool keyframes_hit(const Problem& problem, const Plan& plan) {
  const auto& keyframes = problem.vehicles[0].keyframes;
  for (const Keyframe& keyframe : keyframes)
    for (int axis = 0; axis < kAxisCount; ++axis) {
      double miss = plan.vehicles[0].axes[axis].evaluate(keyframe.time) - *keyframe.fixed[axis][0];
      if (axis == static_cast<int>(Axis::kYaw)) miss = std::remainder(miss, 2.0 * std::numbers::pi);
      if (std::abs(miss) > 1e-8) return false;
    }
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
  if (const auto& report = reference.vehicles[0].feasibility)
    state.counters["report_samples"] = report->samples;  // flatness-map evaluations, grid and refinement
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

// The default one-off plan: with the feasibility report, which dominates small plans.
void BM_PlanKeyframesWithReport(benchmark::State& state) {
  time_plans(state, [](const Problem& problem) { return plan_keyframes(problem); });
}

BENCHMARK(BM_PlanKeyframes)->Apply(segment_grid);
BENCHMARK(BM_PlanKeyframesWithReport)->Apply(segment_grid);
BENCHMARK(BM_ReplanKeyframes)->Apply(segment_grid);

// The position axes of random_problem(segments) as the direct solvers see them:
// nondimensional durations, one fixed pattern, three columns of fixed values, and the sparse
// KKT system of the same problem.
struct PositionSystem {
  std::shared_ptr<const LegendreBasis> basis = LegendreBasis::get(10, 4);
  std::vector<double> durations;
  FixedPattern pattern;
  std::vector<std::vector<FixedValues>> values;
  std::vector<const std::vector<FixedValues>*> fixed;
  std::optional<MinSnapProblem> qp;
  Eigen::MatrixXd constraint_values, costs;

  explicit PositionSystem(int segments) {
    const Problem problem = random_problem(segments);
    const auto& keyframes = problem.vehicles[0].keyframes;
    for (int w = 0; w < segments; ++w)
      durations.push_back(2.0 * (keyframes[w + 1].time - keyframes[w].time) /
                          (keyframes.back().time / segments));
    pattern = fixed_pattern(keyframes, 0);
    values.resize(3);
    for (int axis = 0; axis < 3; ++axis)
      for (const Keyframe& keyframe : keyframes) values[axis].push_back(keyframe.fixed[axis]);
    for (const auto& column : values) fixed.push_back(&column);
    qp.emplace(basis, durations, pattern);
    constraint_values.resize(qp->constraint_count(), 3);
    for (int axis = 0; axis < 3; ++axis) constraint_values.col(axis) = qp->constraint_values(values[axis]);
    costs = Eigen::MatrixXd::Zero(qp->variable_count(), 3);
  }
};

// The KKT solve alone for the three position axes of the same problems (nondimensional,
// one factorisation, three right-hand sides), with the symbolic analysis reused from the
// previous iteration: what a re-plan of an unchanged structure pays in the solver.
void BM_PositionKktSolveWarm(benchmark::State& state) {
  const PositionSystem system(static_cast<int>(state.range(0)));
  snapplan::solvers::EqualityQpSolver solver({.ordering = snapplan::solvers::KktOrdering::kBanded});
  const auto& qp = *system.qp;
  solver.solve(qp.hessian(), qp.constraint_matrix(), system.costs, system.constraint_values);
  for (auto _ : state) {
    const auto result =
        solver.solve(qp.hessian(), qp.constraint_matrix(), system.costs, system.constraint_values);
    if (!result.optimal() || !result.reused_analysis) {
      state.SkipWithError("solve failed or did not reuse its analysis");
      break;
    }
    benchmark::DoNotOptimize(result.primal.data());
  }
  state.counters["segments"] = static_cast<double>(state.range(0));
}

BENCHMARK(BM_PositionKktSolveWarm)->Apply(segment_grid);

// The chain solver (min_snap_chain.h) on the same systems: what a re-plan pays for x, y, z
// once the problem is known, the number to set beside other planners' solve times. Its
// coefficients must equal the sparse KKT solve's to 1e-9 (relative to their largest).
void BM_PositionChainSolveWarm(benchmark::State& state) {
  const int segments = static_cast<int>(state.range(0));
  const PositionSystem system(segments);
  const auto& qp = *system.qp;
  snapplan::solvers::EqualityQpSolver sparse({.ordering = snapplan::solvers::KktOrdering::kBanded});
  const auto reference =
      sparse.solve(qp.hessian(), qp.constraint_matrix(), system.costs, system.constraint_values);
  MinSnapChain chain;
  Eigen::MatrixXd coefficients;
  if (!reference.optimal() ||
      !chain.solve(*system.basis, system.durations, system.pattern, system.fixed, coefficients) ||
      (coefficients - reference.primal).lpNorm<Eigen::Infinity>() >
          1e-9 * reference.primal.lpNorm<Eigen::Infinity>()) {
    state.SkipWithError("the chain solve does not reproduce the sparse KKT solve");
    return;
  }
  for (auto _ : state) {
    chain.solve(*system.basis, system.durations, system.pattern, system.fixed, coefficients);
    benchmark::DoNotOptimize(coefficients.data());
  }
  state.counters["segments"] = segments;
  state.counters["us_per_segment"] =
      benchmark::Counter(static_cast<double>(segments) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_PositionChainSolveWarm)->Apply(segment_grid);

}  // namespace

BENCHMARK_MAIN();
