// Teams (thesis §7.3, Table 7.1): our branch and bound on the thesis's team experiments as
// reconstructed in examples/ (Fig. 7.3, 7.5, 7.7(a), 7.7(b)) and on the single-vehicle
// Fig. 7.2(b) scene of scenarios.h (n_p = 15, n_k = 16), each with our default formulation
// (one face per interval between steps, 2 refinement times) and with the thesis's (one face
// per step): T1, T_opt, nodes and n_b beside the CPLEX figures of Table 7.1 (a 2012 laptop).
// Then random swaps of 2–6 Hummingbirds through a box in the middle, to show how T1 and
// T_opt grow with n_q. Every run is checked to have a plan (optimal, or its gap reported;
// counter collision = 1 where the FCL check found it clipping between the steps).
#include "scenarios.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

namespace {

using namespace snapplan::planner;

struct Experiment {
  const char* name;           // an example file, or "" for Fig. 7.2(b) from scenarios.h
  double n_b, t1_s, t_opt_s;  // Table 7.1
};
constexpr Experiment kTable71[] = {{"", 208, 0.42, 35},
                                   {"team_fig_7_5_large_beneath_small", 270, 0.62, 1230},
                                   {"team_fig_7_3_three_through_a_gap", 300, 0.21, 553},
                                   {"team_fig_7_7a_line_reconfiguration", 324, 0.11, 39},
                                   {"team_fig_7_7b_heterogeneous_line", 324, 0.45, 540}};

Problem experiment_problem(const Experiment& e) {
  if (*e.name == '\0') return snapplan::scenarios::four_obstacles(16);
  std::string name = e.name;
  name += ".json";
  return read_problem_file(std::filesystem::path(SNAPPLAN_EXAMPLES_DIR) / name).problem.value();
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
  const Experiment& e = kTable71[state.range(0)];
  Problem problem = experiment_problem(e);
  if (!per_interval) {
    problem.collision.per_interval = false;
    problem.collision.refine_points = 0;
  }
  state.SetLabel(*e.name ? e.name : "fig_7_2b_four_obstacles");
  run(state, problem);
  state.counters["thesis_n_b"] = e.n_b;
  state.counters["thesis_T1_ms"] = 1e3 * e.t1_s;
  state.counters["thesis_Topt_ms"] = 1e3 * e.t_opt_s;
}
void BM_Table71PerInterval(benchmark::State& state) { BM_Table71(state, true); }
void BM_Table71PerStep(benchmark::State& state) { BM_Table71(state, false); }

// n_q Hummingbirds on a 2 m circle (seeded jitter) fly to the opposite point in 6 s, past a
// 0.4 m box at the centre: every pair conflicts.
Problem random_swap(int vehicles, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.15, 0.15);
  std::vector<std::array<double, 3>> starts, goals;
  for (int q = 0; q < vehicles; ++q) {
    const double angle = 2 * M_PI * q / vehicles + jitter(rng);
    starts.push_back({2 * std::cos(angle), 2 * std::sin(angle), 1.5 + jitter(rng)});
    goals.push_back({-2 * std::cos(angle), -2 * std::sin(angle), 1.5 + jitter(rng)});
  }
  Problem problem =
      snapplan::scenarios::team(std::vector<std::string>(vehicles, "hummingbird"), starts, goals, 6.0);
  problem.basis.coefficients = 9;
  problem.collision.steps_per_segment = 9;
  problem.collision.overlap = false;  // a face per interval keeps the box out between steps
  problem.obstacles.push_back(
      {"box", snapplan::geometry::ConvexPolytope::from_box({{-0.2, -0.2, 0.0}, {0.2, 0.2, 3.0}}), {}, {}});
  return problem;
}

void BM_RandomSwaps(benchmark::State& state) {
  run(state, random_swap(static_cast<int>(state.range(0)), 11));
}

}  // namespace

BENCHMARK(BM_Table71PerInterval)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Table71PerStep)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RandomSwaps)->DenseRange(2, 6)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
