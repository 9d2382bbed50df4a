// Obstacle avoidance (thesis §7.2.3–7.2.4) end to end against an independent reference:
// the same problem written in the power basis (reference_min_snap.h), its face assignments
// enumerated exhaustively — one convex QP for every choice of a face per (obstacle, time
// step) — and the cheapest taken. The planner's branch and bound, with its lazily added
// pairs, must find that optimum. Plus validation of obstacle input.
#include "reference_obstacles.h"
#include "scenarios.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/validation.h"
#include "snapplan/planner/model/vehicle_model.h"

#include <gtest/gtest.h>

#include <chrono>
#include <ostream>
#include <streambuf>
#include <string>
#include <thread>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <sstream>

namespace snapplan::planner {
namespace {

using scenarios::point;

// One vehicle, one segment from (0, 0, 1) to (L, y, 1) at rest, and 1–2 random boxes, each
// around where the obstacle-free plan is at the step nearest the middle (so that most cases
// must detour), no closer to the keyframes than their inflation allows. With the time-step
// overlap (7.6) consecutive steps must stay within the vehicle's 0.55 m: those scenes have
// L = 2 m and 3 steps (4 intervals of 0.5 m); the others L = 4 m.
Problem random_problem(std::mt19937& rng, int obstacles, int steps, bool overlap,
                       Guarantee guarantee = Guarantee::kSamples) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double length = overlap ? 2.0 : 4.0;
  const double duration = 3.0 + 2.0 * unit(rng), end_y = 0.25 * length * (2 * unit(rng) - 1);
  Problem problem = scenarios::with_rest_ends({point(0, 0, 0, 1), point(duration, length, end_y, 1)});
  problem.basis.coefficients = 10;
  problem.collision.steps_per_segment = steps;
  problem.collision.overlap = overlap;
  problem.collision.refine_points = 0;  // the reference imposes the steps only, a face per step
  problem.collision.per_interval = guarantee == Guarantee::kContinuous;
  problem.collision.guarantee = guarantee;
  const double inflation =
      0.5 * 0.55 + problem.collision.margin + 0.05;  // half the vehicle box, margin, room
  for (int o = 0; o < obstacles; ++o) {
    // Rest to rest along a line: the fraction 35u⁴ − 84u⁵ + 70u⁶ − 20u⁷ of the way at u.
    const int step = o == 0 ? (steps + 1) / 2 : steps;
    const double u = step / (steps + 1.0);
    const double along =
        35 * std::pow(u, 4) - 84 * std::pow(u, 5) + 70 * std::pow(u, 6) - 20 * std::pow(u, 7);
    const Eigen::Vector3d centre(length * along, end_y * along + 0.2 * (2 * unit(rng) - 1),
                                 1.0 + 0.2 * (2 * unit(rng) - 1));
    const double room = std::min(centre.x() - inflation, length - centre.x() - inflation);
    const Eigen::Vector3d half(std::clamp(0.1 + 0.25 * unit(rng), 0.02, std::max(room, 0.02)),
                               0.1 + 0.25 * unit(rng), 0.1 + 0.25 * unit(rng));
    problem.obstacles.push_back({"box" + std::to_string(o),
                                 geometry::ConvexPolytope::from_box({centre - half, centre + half}),
                                 {},
                                 {}});
  }
  return problem;
}

// The smallest signed distance of the plan's position to every obstacle inflated by the
// vehicle's box and the margin, at 10⁵ times per second (a moving obstacle where it is then).
double worst_inflated_distance(const Problem& problem, const VehiclePlan& plan) {
  const Eigen::Vector3d size(vehicle_model(problem.vehicles[0]).collision_box.data());
  const double margin = problem.collision.margin;
  const int samples = static_cast<int>(1e5 * plan.end_time());
  double worst = std::numeric_limits<double>::infinity();
  for (const Obstacle& obstacle : problem.obstacles) {
    const bool moves = obstacle.velocity != std::array<double, 3>{} || !obstacle.path.empty();
    const geometry::ConvexPolytope still = obstacle.shape.inflated(size, margin);
    for (int i = 0; i <= samples; ++i) {
      const double t = std::min(plan.end_time() * i / samples, plan.end_time());
      worst = std::min(
          worst,
          (moves ? obstacle.at(t).inflated(size, margin) : still).signed_face_distance(plan.position(t)));
    }
  }
  return worst;
}

// 100 seeded cases (1 obstacle with 2–4 steps, 2 obstacles with 2 steps, or with the overlap
// rows 1 obstacle with 3 steps: up to 6⁴ = 1296 face assignments each): the planner's cost equals the
// enumerated optimum to 1e-8 relative (both are exact QP optima in different bases; rounding is ~1e-12), and
// its positions at the steps are outside every inflated obstacle.
TEST(Obstacles, BranchAndBoundMatchesExhaustiveEnumeration) {
  std::mt19937 rng(77);
  int detours = 0, feasible = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const int obstacles = trial % 3 == 2 ? 2 : 1;
    const bool overlap = trial % 2 == 1;
    const Problem problem = random_problem(rng, overlap ? 1 : obstacles,
                                           overlap          ? 3
                                           : obstacles == 2 ? 2
                                                            : 2 + trial % 3,
                                           overlap);
    const Plan plan = plan_keyframes(problem, {.feasibility = false});
    const double reference = testing::enumerate_assignments(testing::reference_obstacle_miqp(problem));
    if (!std::isfinite(reference)) {
      EXPECT_EQ(plan.status, PlanStatus::kInfeasible) << trial << ": " << plan.report();
      continue;
    }
    // Between its few steps the plan may clip a box: then the FCL check says so.
    ASSERT_TRUE(plan.status == PlanStatus::kOptimal || plan.status == PlanStatus::kCollision)
        << trial << ": " << plan.report();
    ASSERT_EQ(plan.status == PlanStatus::kCollision, plan.vehicles[0].clearance->collision);
    ++feasible;
    const VehiclePlan& vehicle = plan.vehicles[0];
    EXPECT_NEAR(vehicle.cost, reference, 1e-8 * reference) << trial;
    const ObstacleSearch& search = *vehicle.obstacle_search;
    EXPECT_NEAR(search.bound, vehicle.cost, 1e-8 * vehicle.cost);
    detours += search.disjunctions_used > 0;
    const Eigen::Vector3d size(vehicle_model(problem.vehicles[0]).collision_box.data());
    const int steps = problem.collision.steps_per_segment;
    for (const Obstacle& obstacle : problem.obstacles)
      for (int s = 1; s <= steps; ++s) {
        const double t = vehicle.end_time() * s / (steps + 1);
        const Eigen::Vector3d p(vehicle.axis(Axis::kX).evaluate(t), vehicle.axis(Axis::kY).evaluate(t),
                                vehicle.axis(Axis::kZ).evaluate(t));
        EXPECT_GE(obstacle.at(t).inflated(size, problem.collision.margin).signed_face_distance(p), -1e-8)
            << trial;
      }
  }
  EXPECT_GT(detours, 60);  // most cases really had to go around something
  EXPECT_GT(feasible, 80);
}

// The continuous guarantee on 40 seeded cases of the same generator (1 box with 2–3 steps, or
// 2 boxes with 1 step: up to 6⁴ face assignments of the reference's own control points, a
// Taylor expansion in the power basis): where the reference is feasible, the planner's cost
// and bound at the given steps equal the enumerated optimum to 1e-8 relative; where it is not,
// the planner refines the steps (search_collisions) or says infeasible. With the default
// refinement where the restriction binds, the cost is never above that (1e-9) and is below it
// on some cases. No plan ends in collision; at 10⁵ times per second the position is outside
// every inflated obstacle (−1e-9 m: rounding), so FCL's clearance of the real box is at least
// the margin; and the plan's certified clearance, from its own control points, is at least
// the margin and at most what FCL measures.
TEST(Obstacles, ContinuousMatchesExhaustiveEnumerationAndHoldsEverywhere) {
  std::mt19937 rng(78);
  int detours = 0, feasible = 0, refined = 0, lowered = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int obstacles = trial % 3 == 2 ? 2 : 1;
    const Problem problem =
        random_problem(rng, obstacles, obstacles == 2 ? 1 : 2 + trial % 2, false, Guarantee::kContinuous);
    const auto [plan, reference, finer] = testing::plan_against_reference(problem);
    const int steps = problem.collision.steps_per_segment;
    if (plan.status == PlanStatus::kInfeasible) {
      EXPECT_FALSE(std::isfinite(reference)) << trial;
      EXPECT_EQ(finer.status, PlanStatus::kInfeasible) << trial;
      continue;
    }
    ASSERT_EQ(plan.status, PlanStatus::kOptimal) << trial << ": " << plan.report();
    ASSERT_EQ(finer.status, PlanStatus::kOptimal) << trial << ": " << finer.report();
    const VehiclePlan& vehicle = plan.vehicles[0];
    if (std::isfinite(reference)) {
      ++feasible;
      EXPECT_EQ(vehicle.obstacle_search->steps_per_segment, steps) << trial;
      EXPECT_NEAR(vehicle.cost, reference, 1e-8 * reference) << trial;
      EXPECT_NEAR(vehicle.obstacle_search->bound, vehicle.cost, 1e-8 * vehicle.cost);
    } else {  // infeasible at these steps: refined (search_collisions), then checked as any plan
      ++refined;
      EXPECT_GT(vehicle.obstacle_search->steps_per_segment, steps) << trial;
    }
    EXPECT_LE(finer.cost, vehicle.cost * (1 + 1e-9)) << trial;
    lowered += finer.vehicles[0].obstacle_search->split_rounds > 0 && finer.cost < vehicle.cost * (1 - 1e-6);
    detours += vehicle.obstacle_search->disjunctions_used > 0;
    for (const VehiclePlan* checked : {&vehicle, &finer.vehicles[0]}) {
      EXPECT_GE(worst_inflated_distance(problem, *checked), -1e-9) << trial;
      const ClearanceReport& clearance = *checked->clearance;
      EXPECT_GE(clearance.clearance, problem.collision.margin - 1e-9) << trial;
      EXPECT_GE(clearance.certified, problem.collision.margin - 1e-9) << trial;
      EXPECT_LE(clearance.certified, clearance.clearance + 1e-9) << trial;
    }
  }
  EXPECT_GT(detours, 25);
  EXPECT_GT(feasible, 25);
  EXPECT_GT(refined, 0);  // infeasible at their steps, planned with the intervals split
  EXPECT_GT(lowered, 0);  // the refinement where the restriction binds lowered the cost
}

// The issue's scenes: a straight 5 m flight in 4 s past 1 to 3 boxes (then 6 and 12 smaller
// ones) near the straight
// path (16 steps, the default margin, no overlap rows so that the sampled problem is a
// relaxation of the continuous one), every fourth box moving across at up to 0.3 m/s and
// every fifth scene's first obstacle a vertex hull. With the continuous guarantee no plan
// ends in collision; every plan keeps out of every inflated obstacle at 10⁵ times per second
// (−1e-9 m), its FCL clearance and its certified clearance are at least the margin, and its
// cost is at least that of the thesis's face per step at the steps only (a restriction; the
// search's gap is 1e-6), whose plans clip boxes between the steps (status collision).
TEST(Obstacles, ContinuousPlansKeepOutEverywhereOnRandomScenes) {
  std::mt19937 rng(515);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int sampled_collisions = 0, planned = 0;
  for (int scene = 0; scene < 18; ++scene) {
    Problem problem = scenarios::with_rest_ends({point(0, 0, 0, 1), point(4, 5, 0, 1)});
    problem.collision.overlap = false;
    const int boxes = scene < 16 ? 1 + scene % 3 : 6 * (scene - 15);  // then 6 and 12, smaller
    const double scale = std::min(1.0, 3.0 / boxes);
    for (int o = 0; o < boxes; ++o) {
      const Eigen::Vector3d centre(1.2 + 2.6 * (o + unit(rng)) / boxes, 0.5 * (2 * unit(rng) - 1),
                                   1.0 + 0.3 * (2 * unit(rng) - 1));
      const Eigen::Vector3d half =
          scale * Eigen::Vector3d(0.1 + 0.2 * unit(rng), 0.1 + 0.3 * unit(rng), 0.1 + 0.3 * unit(rng));
      Obstacle obstacle{"box" + std::to_string(o),
                        geometry::ConvexPolytope::from_box({centre - half, centre + half}),
                        {},
                        {}};
      if (o == 0 && scene % 5 == 4) {
        std::vector<Eigen::Vector3d> vertices;
        for (int v = 0; v < 8; ++v)
          vertices.push_back(
              centre +
              Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5).cwiseProduct(2 * half));
        obstacle.shape = geometry::ConvexPolytope::from_vertices(vertices);
      }
      if (o == boxes - 1 && scene % 4 == 3) obstacle.velocity = {0.0, 0.3 * (2 * unit(rng) - 1), 0.0};
      problem.obstacles.push_back(std::move(obstacle));
    }
    if (!validate(problem).empty()) continue;  // a box over a keyframe
    Problem sampled = problem;                 // the thesis's method: a face per step, at the steps only
    sampled.collision.guarantee = Guarantee::kSamples;
    sampled.collision.per_interval = false;
    sampled.collision.refine_points = 0;
    const Plan plan = plan_keyframes(problem, {.feasibility = false});
    const Plan thesis = plan_keyframes(sampled, {.feasibility = false});
    sampled_collisions += thesis.status == PlanStatus::kCollision;
    ASSERT_TRUE(plan.status == PlanStatus::kOptimal || plan.status == PlanStatus::kInfeasible)
        << scene << ": " << plan.report();
    if (plan.status != PlanStatus::kOptimal) continue;
    ++planned;
    const VehiclePlan& vehicle = plan.vehicles[0];
    EXPECT_GE(worst_inflated_distance(problem, vehicle), -1e-9) << scene;
    EXPECT_GE(vehicle.clearance->clearance, problem.collision.margin - 1e-9) << scene;
    EXPECT_GE(vehicle.clearance->certified, problem.collision.margin - 1e-9) << scene;
    if (thesis.status == PlanStatus::kOptimal || thesis.status == PlanStatus::kCollision) {
      EXPECT_GE(plan.cost, thesis.cost * (1 - 2e-6)) << scene;
    }
  }
  EXPECT_GE(planned, 16);
  EXPECT_GE(sampled_collisions, 4);
}

// Refinement of a continuous restriction that is too strict: the wall and pillar with one
// step per segment cannot hold a face per half-flight at its control points (infeasible),
// so every interval is split (1 → 3 steps) and the search plans. The result is the plan
// asked with 3 steps directly (the same cost to 1e-9, relative), the plan says the steps it
// used, and its certificates — from the plan's own control points, halved where needed —
// show the margin. A restriction no refinement can meet is infeasible, with the steps tried.
TEST(Obstacles, AnInfeasibleContinuousRestrictionIsRefined) {
  auto read = read_problem_file(SNAPPLAN_EXAMPLES_DIR "/obstacles_wall_and_pillar.json");
  ASSERT_TRUE(read.problem);
  Problem problem = *read.problem;
  problem.collision.steps_per_segment = 1;
  const Plan refined = plan_keyframes(problem, {.feasibility = false});
  ASSERT_EQ(refined.status, PlanStatus::kOptimal) << refined.report();
  EXPECT_EQ(refined.vehicles[0].obstacle_search->steps_per_segment, 3);
  EXPECT_GE(refined.vehicles[0].clearance->certified, problem.collision.margin - 1e-9);
  EXPECT_GE(refined.vehicles[0].clearance->clearance, problem.collision.margin - 1e-9);
  Problem direct = problem;
  direct.collision.steps_per_segment = 3;
  const Plan three = plan_keyframes(direct, {.feasibility = false});
  ASSERT_EQ(three.status, PlanStatus::kOptimal);
  EXPECT_NEAR(refined.cost, three.cost, 1e-9 * three.cost);
  EXPECT_EQ(three.vehicles[0].obstacle_search->steps_per_segment, 3);

  // A start 1 cm in front of a wall at 3 m/s towards it: the control points the keyframe fixes
  // (b_1 = r + v h/N) lie inside the inflated wall at every refinement, so no face holds
  // there. The restriction is infeasible and says so, with the steps tried — not a plan
  // that the clearance check then finds in the wall.
  Problem towards = scenarios::with_rest_ends({point(0, 0, 0, 1), point(4, 0, 6, 1)});
  towards.vehicles[0].keyframes[0].fixed[0][1] = 3.0;
  towards.collision.steps_per_segment = 4;
  towards.obstacles = {{"wall", geometry::ConvexPolytope::from_box({{0.335, -5, -5}, {0.6, 5, 5}}), {}, {}}};
  const Plan none = plan_keyframes(towards, {.feasibility = false});
  ASSERT_EQ(none.status, PlanStatus::kInfeasible) << none.report();
  EXPECT_NE(none.message.find("refined from 4, 9, 19 steps per segment"), std::string::npos) << none.message;
  // The thesis's method (a face per step, at the steps only) plans into the wall.
  towards.collision.guarantee = Guarantee::kSamples;
  towards.collision.per_interval = false;
  towards.collision.refine_points = 0;
  towards.collision.overlap = false;
  EXPECT_EQ(plan_keyframes(towards, {.feasibility = false}).status, PlanStatus::kCollision);
}

// Refinement where the restriction binds (search_collisions) on the wall and pillar at 4 and
// 8 steps per segment, where one face per interval between few steps makes the path round
// the obstacles at step times only: the refined plan costs less than the plan at the given
// steps (by more than 10 %: 1811 -> 742 and 895 -> 733 when measured), and at least the
// uniform restriction whose intervals are the halves of every given one (2 n_k + 1 steps,
// a relaxation of the refined one, whose intervals are unions of those halves; 1e-9). It keeps
// out of every inflated obstacle at 10⁵ times per second (−1e-9 m), and its certified and FCL
// clearances are at least the margin: the certificate follows the split intervals.
TEST(Obstacles, RefinementWhereTheRestrictionBindsLowersTheCostAndStaysSafe) {
  auto read = read_problem_file(SNAPPLAN_EXAMPLES_DIR "/obstacles_wall_and_pillar.json");
  ASSERT_TRUE(read.problem);
  for (const int steps : {4, 8}) {
    Problem problem = *read.problem;
    problem.collision.steps_per_segment = steps;
    const Plan given = plan_keyframes(problem, {.obstacle_refinement_rounds = 0, .feasibility = false});
    const Plan refined = plan_keyframes(problem, {.obstacle_refinement_rounds = 1, .feasibility = false});
    Problem halves = problem;
    halves.collision.steps_per_segment = 2 * steps + 1;
    const Plan uniform = plan_keyframes(halves, {.obstacle_refinement_rounds = 0, .feasibility = false});
    ASSERT_EQ(given.status, PlanStatus::kOptimal) << steps;
    ASSERT_EQ(refined.status, PlanStatus::kOptimal) << steps << ": " << refined.report();
    ASSERT_EQ(uniform.status, PlanStatus::kOptimal) << steps;
    const ObstacleSearch& search = *refined.vehicles[0].obstacle_search;
    EXPECT_EQ(search.split_rounds, 1) << steps;
    EXPECT_GT(search.split_intervals, 0) << steps;
    EXPECT_EQ(search.steps_per_segment, steps);
    EXPECT_LT(refined.cost, 0.9 * given.cost) << steps;
    EXPECT_GE(refined.cost, uniform.cost * (1 - 1e-9)) << steps;
    const VehiclePlan& vehicle = refined.vehicles[0];
    EXPECT_GE(worst_inflated_distance(problem, vehicle), -1e-9) << steps;
    EXPECT_GE(vehicle.clearance->certified, problem.collision.margin - 1e-9) << steps;
    EXPECT_GE(vehicle.clearance->clearance, problem.collision.margin - 1e-9) << steps;
  }
}

// A planted collision: a thin wall across the straight path, checked at only 4 steps and
// no refinement times (the thesis's method), is passed between steps; the FCL check catches
// it (status collision, the wall, a time at which the analytic box overlap confirms it).
// The same 4 steps go around with refinement times added where a candidate cuts the wall,
// and with the default one face per interval; so do 40 steps, and the clearance reported is
// positive and matches the analytic box distance at its time (1e-9).
TEST(Obstacles, CollisionsBetweenStepsAreCaughtByTheClearanceCheck) {
  Problem problem = scenarios::with_rest_ends({point(0, 0, 0, 1), point(4, 4, 0, 1)});
  const geometry::AxisAlignedBox wall{{1.9, -0.6, 0.0}, {2.1, 0.6, 2.0}};
  problem.obstacles.push_back({"wall", geometry::ConvexPolytope::from_box(wall), {}, {}});
  problem.collision.steps_per_segment = 4;
  problem.collision.overlap = false;
  problem.collision.refine_points = 0;
  problem.collision.per_interval = false;
  problem.collision.guarantee = Guarantee::kSamples;
  const Plan clipped = plan_keyframes(problem, {.feasibility = false});
  ASSERT_EQ(clipped.status, PlanStatus::kCollision) << clipped.report();
  const ClearanceReport& hit = *clipped.vehicles[0].clearance;
  EXPECT_EQ(hit.collision_obstacle, "wall");
  const Eigen::Vector3d size(vehicle_model(problem.vehicles[0]).collision_box.data());
  auto position = [](const VehiclePlan& v, double t) {
    return Eigen::Vector3d(v.axis(Axis::kX).evaluate(t), v.axis(Axis::kY).evaluate(t),
                           v.axis(Axis::kZ).evaluate(t));
  };
  const Eigen::Vector3d at = position(clipped.vehicles[0], hit.collision_time);
  EXPECT_TRUE(((at - 0.5 * (wall.min + wall.max)).cwiseAbs().array() <=
               (0.5 * (wall.max - wall.min) + 0.5 * size).array())
                  .all());
  EXPECT_NE(clipped.message.find("steps_per_segment"), std::string::npos);
  // A finer check never checks less: a resolution of 1e-12 m saturates at the most samples
  // (it once overflowed into a single interval and passed the clipped plan).
  Problem finer = problem;
  finer.collision.check_resolution = 1e-12;
  const Plan finer_plan = plan_keyframes(finer, {.feasibility = false});
  ASSERT_EQ(finer_plan.status, PlanStatus::kCollision) << finer_plan.report();
  EXPECT_EQ(finer_plan.vehicles[0].clearance->samples, 200001);

  problem.collision.refine_points = CollisionOptions{}.refine_points;
  const Plan refined = plan_keyframes(problem, {.feasibility = false});
  ASSERT_EQ(refined.status, PlanStatus::kOptimal) << refined.report();
  EXPECT_GT(refined.vehicles[0].obstacle_search->refined, 0);
  EXPECT_GT(refined.vehicles[0].clearance->lower_bound, 0.0);
  problem.collision.per_interval = true;
  const Plan per_interval = plan_keyframes(problem, {.feasibility = false});
  ASSERT_EQ(per_interval.status, PlanStatus::kOptimal) << per_interval.report();
  EXPECT_EQ(per_interval.vehicles[0].obstacle_search->refined, 0);
  EXPECT_GT(per_interval.vehicles[0].clearance->lower_bound, 0.0);

  problem.collision.steps_per_segment = 40;
  const Plan around = plan_keyframes(problem, {.feasibility = false});
  ASSERT_EQ(around.status, PlanStatus::kOptimal) << around.report();
  const ClearanceReport& clear = *around.vehicles[0].clearance;
  EXPECT_FALSE(clear.collision);
  EXPECT_GT(clear.lower_bound, 0.0);
  EXPECT_LE(clear.lower_bound, clear.clearance);
  const Eigen::Vector3d p = position(around.vehicles[0], clear.time);
  Eigen::Vector3d gap;
  for (int a = 0; a < 3; ++a)
    gap[a] = std::max({0.0, wall.min[a] - (p[a] + size[a] / 2), (p[a] - size[a] / 2) - wall.max[a]});
  EXPECT_NEAR(clear.clearance, gap.norm(), 1e-9);
}

// A plan is called clear only when a certified bound shows it. A straight flight passing
// 0.1 m beside a box, checked at a coarse 0.5 m resolution (0.5 s between samples at ~2 m/s),
// is not shown clear by its samples, but its control points (collinear: exact) certify the
// 0.1 m: optimal. A bent flight (one step per segment, a face per step: the thesis's method)
// past a small box on the inside of the bend, at the same resolution, has no colliding sample
// but neither bound is positive: a collision ("may touch", with both bounds) — and at 1 mm
// the check finds the touch. With the continuous guarantee the same problem goes around, its
// control points certifying the margin.
TEST(Obstacles, APlanWhoseCertifiedClearanceIsNotPositiveIsNeverOptimal) {
  Problem problem = scenarios::with_rest_ends({point(0, 0, 0, 1), point(4, 4, 0, 1)});
  const Eigen::Vector3d size(vehicle_model(problem.vehicles[0]).collision_box.data());
  const geometry::AxisAlignedBox box{{1.5, 0.5 * size.y() + 0.1, 0.0}, {2.5, 1.0, 2.0}};
  problem.obstacles.push_back({"box", geometry::ConvexPolytope::from_box(box), {}, {}});
  const Plan certified = plan_keyframes(problem, {.feasibility = false});
  ASSERT_EQ(certified.status, PlanStatus::kOptimal) << certified.report();
  EXPECT_GT(certified.vehicles[0].clearance->lower_bound, 0.0);
  EXPECT_NEAR(certified.vehicles[0].clearance->clearance, 0.1, 1e-6);  // the path stays at y = 0
  problem.collision.check_resolution = 0.5;
  const Plan coarse = plan_keyframes(problem, {.feasibility = false});
  ASSERT_EQ(coarse.status, PlanStatus::kOptimal) << coarse.report();
  EXPECT_LT(coarse.vehicles[0].clearance->lower_bound, 0.0);
  EXPECT_NEAR(coarse.vehicles[0].clearance->certified, 0.1, 1e-9);

  Problem bent = scenarios::with_rest_ends({point(0, 0, 0, 1), point(2, 2, 1.4, 1), point(4, 4, 0, 1)});
  bent.obstacles.push_back(
      {"box", geometry::ConvexPolytope::from_box({{0.92, 0.55, 0.0}, {1.02, 0.65, 2.0}}), {}, {}});
  bent.collision.steps_per_segment = 1;
  bent.collision.overlap = false;
  bent.collision.refine_points = 0;
  bent.collision.per_interval = false;
  bent.collision.guarantee = Guarantee::kSamples;
  bent.collision.check_resolution = 0.5;
  const Plan touching = plan_keyframes(bent, {.feasibility = false});
  ASSERT_EQ(touching.status, PlanStatus::kCollision) << touching.report();
  const ClearanceReport& report = *touching.vehicles[0].clearance;
  EXPECT_GT(report.clearance, 0.0);
  EXPECT_LT(report.lower_bound, 0.0);
  EXPECT_LT(report.certified, 0.0);
  EXPECT_EQ(report.collision_obstacle, "box");
  EXPECT_NE(touching.message.find("may touch obstacle \"box\""), std::string::npos) << touching.message;
  EXPECT_NE(touching.message.find("guarantee \"continuous\""), std::string::npos) << touching.message;
  bent.collision.check_resolution = 1e-3;
  const Plan fine = plan_keyframes(bent, {.feasibility = false});
  ASSERT_EQ(fine.status, PlanStatus::kCollision);
  EXPECT_EQ(fine.vehicles[0].clearance->clearance, 0.0);  // a sample collides

  bent.collision.per_interval = true;
  bent.collision.guarantee = Guarantee::kContinuous;
  const Plan around = plan_keyframes(bent, {.feasibility = false});
  ASSERT_EQ(around.status, PlanStatus::kOptimal) << around.report();
  EXPECT_GE(around.vehicles[0].clearance->certified, bent.collision.margin - 1e-9);
  EXPECT_GE(around.vehicles[0].clearance->clearance, bent.collision.margin - 1e-9);
}

// A moving obstacle (a door sliding across the path at 0.5 m/s) is avoided where it is at
// each step, not where it started: the plan differs from the static door's, keeps out of
// the moving inflated door at every step, and the FCL check follows the door (clearance
// positive, recomputed analytically at its time with the door's offset, 1e-9). The search
// is deterministic: the same problem gives bit-identical coefficients.
TEST(Obstacles, MovingObstaclesAndDeterminism) {
  Problem problem = scenarios::with_rest_ends({point(0, 0, 0, 1), point(4, 4, 0, 1)});
  problem.collision.steps_per_segment = 40;
  problem.collision.overlap = false;
  const geometry::AxisAlignedBox door{{1.9, -1.5, 0.0}, {2.1, -0.5, 2.0}};
  problem.obstacles.push_back({"door", geometry::ConvexPolytope::from_box(door), {0.0, 0.5, 0.0}, {}});
  const Plan moving = plan_keyframes(problem, {.feasibility = false});
  ASSERT_EQ(moving.status, PlanStatus::kOptimal) << moving.report();
  Problem still = problem;
  still.obstacles[0].velocity = {};
  const Plan fixed = plan_keyframes(still, {.feasibility = false});
  ASSERT_EQ(fixed.status, PlanStatus::kOptimal) << fixed.report();
  EXPECT_GT(std::abs(moving.cost - fixed.cost), 1e-6 * fixed.cost);
  const VehiclePlan& v = moving.vehicles[0];
  const Eigen::Vector3d size(vehicle_model(problem.vehicles[0]).collision_box.data());
  auto position = [&](double t) {
    return Eigen::Vector3d(v.axis(Axis::kX).evaluate(t), v.axis(Axis::kY).evaluate(t),
                           v.axis(Axis::kZ).evaluate(t));
  };
  for (int s = 1; s <= 40; ++s) {
    const double t = 4.0 * s / 41;
    EXPECT_GE(
        problem.obstacles[0].at(t).inflated(size, problem.collision.margin).signed_face_distance(position(t)),
        -1e-8);
  }
  const ClearanceReport& clear = *v.clearance;
  ASSERT_FALSE(clear.collision);
  const Eigen::Vector3d shift(0.0, 0.5 * clear.time, 0.0), p = position(clear.time);
  Eigen::Vector3d gap;
  for (int a = 0; a < 3; ++a)
    gap[a] = std::max({0.0, door.min[a] + shift[a] - (p[a] + size[a] / 2),
                       (p[a] - size[a] / 2) - (door.max[a] + shift[a])});
  EXPECT_NEAR(clear.clearance, gap.norm(), 1e-9);
  const Plan again = plan_keyframes(problem, {.feasibility = false});
  for (int a = 0; a < 3; ++a) EXPECT_EQ(again.vehicles[0].axes[a].coefficients(0), v.axes[a].coefficients(0));
}

// The search's incumbents, streamed through PlanOptions::on_incumbent (the service's
// intermediate replies), on the four-box scene (n_k = 24): numbered 1, 2, …, each cheaper
// than the one before, each bound below its cost and below the optimum at the given steps
// (1e-9 relative: both are QP objectives mapped by one factor; the refinement where the
// restriction binds goes lower), and the last one is the plan, bit for bit. A node limit
// (refinement off) keeps the best so far (status feasible, a positive gap); an interruption
// abandons planning.
TEST(Obstacles, IncumbentsImproveALimitKeepsTheBestAnInterruptionAbandons) {
  const Problem problem = scenarios::four_obstacles(24);
  std::vector<IncumbentPlan> incumbents;
  const Plan plan = plan_keyframes(
      problem,
      {.feasibility = false, .on_incumbent = [&](const IncumbentPlan& i) { incumbents.push_back(i); }});
  ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.report();
  ASSERT_GE(incumbents.size(), 2u);
  const VehiclePlan& final_plan = plan.vehicles[0];
  for (size_t i = 0; i < incumbents.size(); ++i) {
    EXPECT_EQ(incumbents[i].vehicles, std::vector<size_t>{0});
    EXPECT_EQ(incumbents[i].number, static_cast<int>(i) + 1);
    EXPECT_LE(incumbents[i].bound, incumbents[i].cost * (1 + 1e-9)) << i;
    if (i > 0) {
      EXPECT_LT(incumbents[i].cost, incumbents[i - 1].cost) << i;
    }
  }
  for (int a = 0; a < kAxisCount; ++a)
    for (int w = 0; w < final_plan.axes[a].segment_count(); ++w)
      EXPECT_EQ(incumbents.back().plans.front().axes[a].coefficients(w), final_plan.axes[a].coefficients(w));

  // A node limit (half the nodes the proof took, at the given steps) keeps the best plan so
  // far: the last incumbent of that search.
  const Plan given_steps = plan_keyframes(problem, {.obstacle_refinement_rounds = 0, .feasibility = false});
  ASSERT_EQ(given_steps.status, PlanStatus::kOptimal);
  EXPECT_GE(given_steps.cost, final_plan.cost * (1 - 1e-12));  // refinement never raises the cost
  // Every bound streamed is one of the restriction then searched: the given steps' (whose
  // optimum is above it) or a finer one's (whose optimum is lower still).
  for (const IncumbentPlan& incumbent : incumbents) EXPECT_LE(incumbent.bound, given_steps.cost * (1 + 1e-9));
  Problem limited = problem;
  limited.collision.node_limit = given_steps.vehicles[0].obstacle_search->nodes / 2;
  std::vector<IncumbentPlan> early;
  const Plan kept =
      plan_keyframes(limited, {.obstacle_refinement_rounds = 0,
                               .feasibility = false,
                               .on_incumbent = [&](const IncumbentPlan& i) { early.push_back(i); }});
  ASSERT_EQ(kept.status, PlanStatus::kFeasible) << kept.report();
  ASSERT_FALSE(early.empty());
  EXPECT_EQ(kept.vehicles[0].cost, early.back().plans.front().cost);
  EXPECT_GT(kept.vehicles[0].cost, final_plan.cost * (1 + 1e-9));
  EXPECT_GT(kept.vehicles[0].obstacle_search->gap, 0.0);
  EXPECT_LE(kept.vehicles[0].obstacle_search->nodes, limited.collision.node_limit);
  EXPECT_FALSE(kept.vehicles[0].clearance->collision);

  // An interruption after the first incumbent abandons the plan at once: no further
  // incumbent, no plan.
  std::vector<IncumbentPlan> first;
  const Plan interrupted =
      plan_keyframes(problem, {.feasibility = false,
                               .interrupted = [&] { return !first.empty(); },
                               .on_incumbent = [&](const IncumbentPlan& i) { first.push_back(i); }});
  EXPECT_EQ(interrupted.status, PlanStatus::kSolverFailed);
  EXPECT_EQ(interrupted.message, "interrupted");
  EXPECT_TRUE(interrupted.vehicles.empty());
  EXPECT_EQ(first.size(), 1u);
}

// The time limit, not the node limit, makes a plan `timeout`: the first incumbent's callback
// outlasts the 0.5 s limit, so the search stops at its next node with that incumbent and an
// open gap. (The sleep forces the limit; no time is asserted.)
TEST(Obstacles, ATimeLimitGivesTimeoutWithTheBestPlan) {
  Problem problem = scenarios::four_obstacles(24);
  problem.collision.time_limit_s = 0.5;
  std::vector<IncumbentPlan> incumbents;
  const Plan plan =
      plan_keyframes(problem, {.feasibility = false, .on_incumbent = [&](const IncumbentPlan& i) {
                                 incumbents.push_back(i);
                                 if (incumbents.size() == 1)
                                   std::this_thread::sleep_for(std::chrono::milliseconds(600));
                               }});
  ASSERT_EQ(plan.status, PlanStatus::kTimeout) << plan.report();
  ASSERT_EQ(incumbents.size(), 1u);
  ASSERT_EQ(plan.vehicles.size(), 1u);
  EXPECT_EQ(plan.vehicles[0].cost, incumbents[0].plans.front().cost);
  EXPECT_EQ(plan.vehicles[0].obstacle_search->status, solvers::SearchStatus::kFeasible);
  EXPECT_GT(plan.vehicles[0].obstacle_search->gap, 0.0);
  EXPECT_FALSE(plan.vehicles[0].clearance->collision);
  EXPECT_TRUE(plan.ok());
}

// The wall and pillar example at these steps per segment and time limit.
Problem wall_and_pillar(int steps_per_segment, double time_limit_s) {
  auto read = read_problem_file(SNAPPLAN_EXAMPLES_DIR "/obstacles_wall_and_pillar.json");
  EXPECT_TRUE(read.problem) << read.errors.size() << " error(s)";
  Problem problem = read.problem.value_or(Problem{});
  problem.collision.steps_per_segment = steps_per_segment;
  problem.collision.time_limit_s = time_limit_s;
  return problem;
}

// A search log that outlasts the time limit when the first search reports it is done (it
// sleeps then), so that the clock runs out between that search and what follows it.
class SleepsAtTheFirstDone : public std::streambuf {
 public:
  explicit SleepsAtTheFirstDone(std::chrono::milliseconds sleep) : sleep_(sleep) {}
  bool slept() const { return slept_; }

 protected:
  std::streamsize xsputn(const char* text, std::streamsize count) override {
    log_.append(text, static_cast<size_t>(count));
    if (!slept_ && log_.find("done") != std::string::npos) {
      slept_ = true;
      std::this_thread::sleep_for(sleep_);
    }
    return count;
  }
  int overflow(int c) override {
    if (c == traits_type::eof()) return c;
    const char character = static_cast<char>(c);
    xsputn(&character, 1);
    return c;
  }

 private:
  std::chrono::milliseconds sleep_;
  std::string log_;
  bool slept_ = false;
};

// The clock ending the refinement of an infeasible continuous restriction: the wall and
// pillar at 1 step per segment is infeasible as restricted and plans at 3 (the test above);
// when the first search's end outlasts the 1 s limit, the refinement to 3 never runs, and the
// plan fails naming the time limit — it is never called infeasible. (The sleep forces the
// limit; no time is asserted.)
TEST(Obstacles, ATimeLimitEndingTheRefinementOfAnInfeasibleRestrictionIsNotInfeasible) {
  const Problem problem = wall_and_pillar(1, 1.0);
  SleepsAtTheFirstDone sleeper(std::chrono::milliseconds(1100));
  std::ostream log(&sleeper);
  const Plan cut = plan_keyframes(problem, {.feasibility = false, .search_log = &log});
  EXPECT_TRUE(sleeper.slept());
  EXPECT_EQ(cut.status, PlanStatus::kSolverFailed) << cut.report();
  EXPECT_TRUE(cut.vehicles.empty());
  EXPECT_NE(
      cut.message.find("time limit (collision.time_limit_s) stopped the refinement to 3 steps per segment"),
      std::string::npos)
      << cut.message;
  EXPECT_NE(cut.message.find("not shown infeasible"), std::string::npos) << cut.message;
}

// The time limit, not the node budget, ending the refinement where the restriction binds
// makes the plan `timeout`, never `optimal`: on the wall and pillar at 4 steps per segment,
// the callback of the first split round's optimum (the only incumbent below the unrefined
// optimum: the first search's never are) outlasts the 2 s limit, so the second round never
// starts. Untimed, that round would only have found that splitting again gains nothing; cut,
// nobody knows, and the plan (the first round's optimum, the same cost as a plan limited to
// that round by `obstacle_refinement_rounds`) says `timeout`. (The sleep forces the limit;
// no time is asserted.)
TEST(Obstacles, ATimeLimitEndingTheSplitRoundsGivesTimeoutNotOptimal) {
  const Problem problem = wall_and_pillar(4, 2.0);
  const Plan given = plan_keyframes(problem, {.obstacle_refinement_rounds = 0, .feasibility = false});
  const Plan one_round = plan_keyframes(problem, {.obstacle_refinement_rounds = 1, .feasibility = false});
  const Plan all_rounds = plan_keyframes(problem, {.feasibility = false});
  ASSERT_EQ(one_round.status, PlanStatus::kOptimal) << one_round.report();
  ASSERT_EQ(all_rounds.status, PlanStatus::kOptimal) << all_rounds.report();
  // Untimed, a second round runs (its search near the optimum: more nodes) and gains nothing.
  ASSERT_GT(all_rounds.vehicles[0].obstacle_search->nodes, one_round.vehicles[0].obstacle_search->nodes);
  int slept = 0;
  const Plan cut = plan_keyframes(
      problem, {.feasibility = false, .on_incumbent = [&](const IncumbentPlan& incumbent) {
                  if (incumbent.plans.front().cost < given.vehicles[0].cost * (1 - 1e-9) && slept++ == 0)
                    std::this_thread::sleep_for(std::chrono::milliseconds(2100));
                }});
  EXPECT_EQ(slept, 1);
  ASSERT_EQ(cut.status, PlanStatus::kTimeout) << cut.report();
  EXPECT_NE(cut.message.find("ran out of time"), std::string::npos) << cut.message;
  ASSERT_EQ(cut.vehicles.size(), 1u);
  EXPECT_EQ(cut.vehicles[0].obstacle_search->split_rounds, 1);
  EXPECT_EQ(cut.vehicles[0].cost, one_round.vehicles[0].cost);
  EXPECT_TRUE(cut.ok());
}

// Bad obstacle input is named: overlapping shapes in one entry, an empty box, a keyframe
// inside an inflated obstacle, a flat vertex set, nonsense collision options.
TEST(Obstacles, BadObstaclesAreNamed) {
  const char* header = R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q", "keyframes": [
      {"t": 0, "position": [0, 0, 1]}, {"t": 3, "position": [4, 0, 1]}]}], )";
  const std::pair<const char*, const char*> cases[] = {
      {R"("obstacles": [{"id": "a", "box": {"min": [1,1,1], "max": [2,2,2]}, "vertices": [[0,0,0]]}]})",
       "obstacles[0]"},
      {R"("obstacles": [{"id": "a", "box": {"min": [1,1,1], "max": [1,2,2]}}]})", "obstacles[0].box"},
      {R"("obstacles": [{"id": "a", "box": {"min": [3.8,-1,0], "max": [4.5,1,2]}}]})",
       "vehicles[0].keyframes[1].position"},
      {R"("obstacles": [{"id": "a", "vertices": [[0,0,0],[1,0,0],[0,1,0],[1,1,0]]}]})", "obstacles[0]"},
      {R"("obstacles": [], "collision": {"steps_per_segment": 0}})", "collision.steps_per_segment"},
      // A face per step cannot hold the path between steps: continuous needs per_interval.
      {R"("obstacles": [], "collision": {"per_interval": false}})", "collision.guarantee"},
      {R"("obstacles": [], "collision": {"guarantee": "always"}})", "collision.guarantee"},
      {R"("obstacles": [{"id": "a", "box": {"min": [1,1,1], "max": [2,2,2]}}, {"id": "a", "box": {"min": [1,1,5], "max": [2,2,6]}}]})",
       "obstacles[1].id"},
  };
  for (const auto& [tail, path] : cases) {
    const ProblemReadResult read = read_problem_text(std::string(header) + tail);
    ASSERT_FALSE(read.problem) << tail;
    bool named = false;
    for (const ValidationError& e : read.errors) named |= e.path == path;
    EXPECT_TRUE(named) << tail << " -> " << to_string(read.errors.front());
  }
}

// Obstacle geometry is sized before it is computed: a vertex hull over kMaxObstacleVertices
// points and a polytope over kMaxObstacleFaces faces are refused by name. At the limit, and
// far from the origin (a hull 1e7 m away, and Earth-centred coordinates, where the hull
// once missed its own vertices and threw), the hull reads back with every point inside it
// and a face through each of the points in convex position.
TEST(Obstacles, ObstacleGeometryIsSizedBeforeItIsComputed) {
  const std::string header = R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q", "keyframes": [
      {"t": 0, "position": [0, 0, 1]}, {"t": 3, "position": [4, 0, 1]}]}], "obstacles": [{"id": "a", )";
  std::mt19937 random(5);
  std::normal_distribution<double> normal;
  auto sphere = [&](int count, const Eigen::Vector3d& centre) {
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < count; ++i)
      points.push_back(centre + Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized());
    return points;
  };
  auto vertices_json = [](const std::vector<Eigen::Vector3d>& points) {
    std::ostringstream text;
    text.precision(17);
    text << R"("vertices": [)";
    for (size_t i = 0; i < points.size(); ++i)
      text << (i ? "," : "") << "[" << points[i].x() << "," << points[i].y() << "," << points[i].z() << "]";
    return text.str() + "]}]}";
  };
  const ProblemReadResult too_many =
      read_problem_text(header + vertices_json(sphere(kMaxObstacleVertices + 1, {10, 10, 10})));
  ASSERT_FALSE(too_many.problem);
  EXPECT_EQ(too_many.errors.front().path, "obstacles[0].vertices");
  EXPECT_NE(too_many.errors.front().reason.find("at most 128"), std::string::npos);
  std::ostringstream faces;
  faces << R"("polytope": {"A": [)";
  std::vector<double> offsets;
  for (int f = 0; f <= kMaxObstacleFaces; ++f) {  // tangent planes of a unit sphere at (10, 10, 10)
    const Eigen::Vector3d n = Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized();
    faces << (f ? "," : "") << "[" << n.x() << "," << n.y() << "," << n.z() << "]";
    offsets.push_back(1.0 + n.dot(Eigen::Vector3d(10, 10, 10)));
  }
  faces << R"(], "b": [)";
  for (size_t f = 0; f < offsets.size(); ++f) faces << (f ? "," : "") << offsets[f];
  const ProblemReadResult too_many_faces = read_problem_text(header + faces.str() + "]}}]}");
  ASSERT_FALSE(too_many_faces.problem);
  EXPECT_EQ(too_many_faces.errors.front().path, "obstacles[0]");
  EXPECT_NE(too_many_faces.errors.front().reason.find("at most 256"), std::string::npos);
  for (const Eigen::Vector3d& centre : {Eigen::Vector3d(1e7, 0, 0), Eigen::Vector3d(4.2e6, 1.7e6, 4.5e6)}) {
    const std::vector<Eigen::Vector3d> points = sphere(kMaxObstacleVertices, centre);
    const ProblemReadResult read = read_problem_text(header + vertices_json(points));
    ASSERT_TRUE(read.problem) << to_string(read.errors.front());
    const geometry::ConvexPolytope& hull = read.problem->obstacles[0].shape;
    for (const Eigen::Vector3d& p : points) {
      const Eigen::VectorXd gaps = hull.normals * p - hull.offsets;
      EXPECT_LT(gaps.maxCoeff(), 1e-8) << "a point outside its hull";  // 1e-8 m: ~1e-15 of 1e7
      EXPECT_GT(gaps.maxCoeff(), -1e-8) << "a point in convex position is on a face";
    }
  }
}

}  // namespace
}  // namespace snapplan::planner
