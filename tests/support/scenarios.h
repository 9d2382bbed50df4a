#pragma once
// Scenarios shared by the benchmarks and the tests (the smallest of each benchmark also runs
// as a test): each says where it comes from in the thesis.
#include "snapplan/planner/model/problem.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>
#include <vector>

namespace snapplan::scenarios {

using planner::Keyframe;
using planner::Problem;

// A keyframe fixing the position (and yaw 0).
inline Keyframe point(double t, double x, double y, double z) {
  Keyframe k;
  k.time = t;
  k.fixed[0][0] = x;
  k.fixed[1][0] = y;
  k.fixed[2][0] = z;
  k.fixed[3][0] = 0.0;
  return k;
}

// One vehicle "quad" through the keyframes, at rest at both ends (velocity, acceleration,
// jerk and yaw rate zero), as a problem file would default them for snap.
inline Problem with_rest_ends(std::vector<Keyframe> keyframes) {
  for (Keyframe* k : {&keyframes.front(), &keyframes.back()}) {
    for (int a = 0; a < 3; ++a)
      for (int order = 1; order <= 3; ++order) k->fixed[a][order] = 0.0;
    k->fixed[3][1] = 0.0;
  }
  Problem problem;
  planner::Vehicle vehicle;
  vehicle.id = "quad";
  vehicle.keyframes = std::move(keyframes);
  problem.vehicles.push_back(std::move(vehicle));
  return problem;
}

// Thesis §7.3: a team, vehicle q of model models[q] from starts[q] to goals[q] in
// `duration` s, at rest at both ends, ids "v0", "v1", ….
inline Problem team(const std::vector<std::string>& models, const std::vector<std::array<double, 3>>& starts,
                    const std::vector<std::array<double, 3>>& goals, double duration) {
  Problem problem;
  for (size_t q = 0; q < models.size(); ++q) {
    Problem one = with_rest_ends({point(0, starts[q][0], starts[q][1], starts[q][2]),
                                  point(duration, goals[q][0], goals[q][1], goals[q][2])});
    char id[24];  // (not "v" + std::to_string(q): GCC 12's -Wrestrict misfires on it, bug 105329)
    std::snprintf(id, sizeof id, "v%zu", q);
    one.vehicles[0].id = id;
    one.vehicles[0].model = models[q];
    problem.vehicles.push_back(std::move(one.vehicles[0]));
  }
  return problem;
}

// The axis-aligned box around a segment's keyframes, `margin` beyond them on every side, as
// the polytope {p : A p ≤ b} the position must stay in on that segment.
inline planner::PolytopeCorridor box_around_segment(const std::vector<Keyframe>& keyframes, int segment,
                                                    double margin, planner::Guarantee guarantee) {
  planner::PolytopeCorridor box;
  box.segment = segment;
  box.guarantee = guarantee;
  for (int a = 0; a < 3; ++a) {
    const double from = *keyframes[segment].fixed[a][0], to = *keyframes[segment + 1].fixed[a][0];
    std::array<double, 3> normal{};
    normal[a] = 1.0;
    box.normals.push_back(normal);
    box.offsets.push_back(std::max(from, to) + margin);
    normal[a] = -1.0;
    box.normals.push_back(normal);
    box.offsets.push_back(-(std::min(from, to) - margin));
  }
  return box;
}

// Thesis §6.3.2, flying through a thrown hoop: from rest at (0, 0, 1), reach
// (1.6, dy, 1 − 0.6) = (goal_x, dy, goal_z) in 0.9 s with the final y velocity zero and every
// other final derivative free (the thesis frees the x and z velocities). dy = 0.4 m is the
// thesis's worst case (Fig. 6.5).
inline Problem thrown_hoop(double goal_x = 1.6, double dy = 0.0, double goal_z = 0.4) {
  Keyframe start, end;
  start.time = 0.0;
  end.time = 0.9;
  const double from[3] = {0.0, 0.0, 1.0}, to[3] = {goal_x, dy, goal_z};
  for (int a = 0; a < 3; ++a) {
    start.fixed[a][0] = from[a];
    end.fixed[a][0] = to[a];
    for (int order = 1; order <= 3; ++order) start.fixed[a][order] = 0.0;
  }
  end.fixed[1][1] = 0.0;
  start.fixed[3][0] = end.fixed[3][0] = 0.0;
  start.fixed[3][1] = end.fixed[3][1] = 0.0;
  Problem problem;
  planner::Vehicle vehicle;
  vehicle.id = "quad";
  vehicle.keyframes = {start, end};
  problem.vehicles.push_back(std::move(vehicle));
  return problem;
}

// Thesis §7.2.3–7.2.4, in the spirit of Fig. 7.2 (one quadrotor, four box obstacles,
// n_p = 15, n_k = 16): from (0, 0, 1) to (6, 0, 1) in 6 s through staggered boxes.
inline Problem four_obstacles(int steps = 16) {
  Problem problem = with_rest_ends({point(0, 0, 0, 1), point(6, 6, 0, 1)});
  problem.basis.coefficients = 15;
  problem.collision.steps_per_segment = steps;
  problem.collision.margin = 0.2;
  const double boxes[4][6] = {{1.0, -1.5, 0.0, 1.4, 0.3, 2.5},
                              {2.4, -0.2, 0.0, 2.8, 1.5, 2.5},
                              {3.6, -1.5, 0.0, 4.0, 0.2, 2.5},
                              {4.8, -0.4, 0.0, 5.2, 1.2, 2.5}};
  for (int o = 0; o < 4; ++o)
    problem.obstacles.push_back(
        {"box" + std::to_string(o),
         geometry::ConvexPolytope::from_box(
             {{boxes[o][0], boxes[o][1], boxes[o][2]}, {boxes[o][3], boxes[o][4], boxes[o][5]}}),
         {},
         {}});
  return problem;
}

// Thesis Fig. 6.1: four keyframes, a corridor d = 0.05 with n_c = 8 on the 2nd segment.
inline Problem figure_6_1() {
  Problem problem =
      with_rest_ends({point(0, 0, 0, 1), point(1.5, 1, 1.2, 1), point(3, 2.5, 1, 1), point(4.5, 3, 0, 1)});
  problem.vehicles[0].corridors.push_back({1, 0.05, 8});
  return problem;
}

// In the spirit of §6.3.1: keyframes 0.25 m either side of three gaps, 1 cm corridors
// through the gaps, 1 m elsewhere.
inline Problem three_hoops() {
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

}  // namespace snapplan::scenarios
