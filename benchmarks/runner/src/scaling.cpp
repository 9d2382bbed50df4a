#include "snapplan/bench/scaling.h"

#include "snapplan/planner/io/problem_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace snapplan::bench {

namespace {

using nlohmann::json;

json keyframe(double t, double x, double y, double z) { return {{"t", t}, {"position", {x, y, z}}}; }

json problem_with(json vehicles) {
  return {{"format", planner::kProblemFormat}, {"vehicles", std::move(vehicles)}};
}

// A random walk of `segments` steps of up to 1 m per axis, z kept in [0.5, 3] m.
json random_chain(int segments, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> step(-1.0, 1.0);
  double x = 0.0, y = 0.0, z = 1.5;
  json keyframes = json::array({keyframe(0.0, x, y, z)});
  for (int s = 1; s <= segments; ++s) {
    x += step(rng);
    y += step(rng);
    z = std::clamp(z + step(rng), 0.5, 3.0);
    keyframes.push_back(keyframe(s, x, y, z));
  }
  return {{"id", "quad"}, {"keyframes", std::move(keyframes)}};
}

}  // namespace

std::string keyframe_chain_text(int segments, uint64_t seed) {
  return problem_with(json::array({random_chain(segments, seed)})).dump();
}

std::string corridor_chain_text(int segments, uint64_t seed) {
  json vehicle = random_chain(segments, seed);
  vehicle["corridors"] = json::array();
  for (int s = 0; s < segments; ++s) vehicle["corridors"].push_back({{"segment", s}, {"half_width", 0.05}});
  return problem_with(json::array({std::move(vehicle)})).dump();
}

std::string box_field_text(int boxes, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> shift(-0.3, 0.3);
  json keyframes = json::array(), obstacles = json::array();
  for (int k = 0; k <= boxes; ++k) keyframes.push_back(keyframe(1.2 * k, 1.5 * k, 0.0, 1.0));
  for (int k = 0; k < boxes; ++k) {
    const double x = 1.5 * k + 0.75, y = shift(rng);
    obstacles.push_back({{"id", "box" + std::to_string(k)},
                         {"box", {{"min", {x - 0.2, y - 0.2, 0.0}}, {"max", {x + 0.2, y + 0.2, 2.5}}}}});
  }
  // Interior keyframes fix the position only; the vehicle passes each box within its segment.
  json problem = problem_with(json::array({{{"id", "quad"}, {"keyframes", std::move(keyframes)}}}));
  problem["obstacles"] = std::move(obstacles);
  problem["collision"] = {{"steps_per_segment", 8}};
  return problem.dump();
}

std::string team_swap_text(int vehicles, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.15, 0.15);
  json team = json::array();
  for (int q = 0; q < vehicles; ++q) {
    const double angle = 2.0 * M_PI * q / vehicles + jitter(rng);
    const double z_start = 1.5 + jitter(rng), z_goal = 1.5 + jitter(rng);
    team.push_back({{"id", "v" + std::to_string(q)},
                    {"model", "hummingbird"},
                    {"keyframes",
                     {keyframe(0.0, 2.0 * std::cos(angle), 2.0 * std::sin(angle), z_start),
                      keyframe(6.0, -2.0 * std::cos(angle), -2.0 * std::sin(angle), z_goal)}}});
  }
  json problem = problem_with(std::move(team));
  problem["basis"] = {{"coefficients", 9}};
  problem["collision"] = {{"steps_per_segment", 9}, {"overlap", false}};
  problem["obstacles"] =
      json::array({{{"id", "pillar"}, {"box", {{"min", {-0.2, -0.2, 0.0}}, {"max", {0.2, 0.2, 3.0}}}}}});
  return problem.dump();
}

const std::vector<ScalingFamily>& scaling_families() {
  static const std::vector<ScalingFamily> families = {
      {"chain", "segments", {2, 10, 100, 1000, 10000}},
      {"corridor", "segments", {2, 5, 10, 20, 40}},
      {"boxes", "boxes", {1, 2, 3, 4, 6}},
      {"team", "vehicles", {2, 3, 4, 5}},
  };
  return families;
}

Suite scaling_suite(uint64_t seed, int max_size) {
  Suite suite;
  suite.name = "scaling";
  suite.description = "random families by size (seed " + std::to_string(seed) + ")";
  suite.runs = 3;
  for (const ScalingFamily& family : scaling_families())
    for (int size : family.sizes) {
      if (size > max_size) continue;
      const std::string text = family.name == "chain"      ? keyframe_chain_text(size, seed)
                               : family.name == "corridor" ? corridor_chain_text(size, seed)
                               : family.name == "boxes"    ? box_field_text(size, seed)
                                                           : team_swap_text(size, seed);
      BenchCase bench_case;
      bench_case.name = family.name + "_" + std::to_string(size);
      bench_case.family = family.name;
      bench_case.size = size;
      bench_case.feasibility = false;
      planner::ProblemReadResult read = planner::read_problem_text(text);
      if (!read.problem) throw std::logic_error("generated " + bench_case.name + " is invalid");
      bench_case.problem = std::move(read.problem);
      suite.cases.push_back(std::move(bench_case));
    }
  return suite;
}

}  // namespace snapplan::bench
