// Teams (thesis §7.3): the joint mixed-integer problem against an independent enumeration,
// the downwash rule, the relative cost weights (7.7), the separation checks of every returned
// plan, and bad team input.
#include "reference_obstacles.h"
#include "scenarios.h"
#include "snapplan/planner/analysis/plan_scaling.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace snapplan::planner {
namespace {

// Two Hummingbirds swapping along x in 3 s with random lateral and vertical offsets (small:
// their straight paths meet), weights in [0.5, 3], and optionally one box between them.
Problem random_swap(std::mt19937& rng, int steps, bool per_interval, bool obstacle,
                    Guarantee guarantee = Guarantee::kSamples) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double dy = 0.3 * (2 * unit(rng) - 1), dz = 0.3 * (2 * unit(rng) - 1);
  Problem problem = scenarios::team({"hummingbird", "hummingbird"}, {{{0, 0, 1}}, {{3, dy, 1 + dz}}},
                                    {{{3, 0, 1}}, {{0, dy, 1 + dz}}}, 3.0);
  problem.basis.coefficients = 10;
  problem.collision.steps_per_segment = steps;
  problem.collision.overlap = false;
  problem.collision.per_interval = per_interval;
  problem.collision.refine_points = per_interval ? 1 : 0;
  problem.collision.guarantee = guarantee;
  problem.collision.relative_gap = 1e-12;
  for (Vehicle& vehicle : problem.vehicles) vehicle.weight = 0.5 + 2.5 * unit(rng);
  if (obstacle) {
    const Eigen::Vector3d centre(1.5, 1.2 + 0.4 * unit(rng), 1.0 + 0.4 * (2 * unit(rng) - 1)),
        half(0.3, 0.3, 0.3);
    problem.obstacles.push_back(
        {"box", geometry::ConvexPolytope::from_box({centre - half, centre + half}), {}, {}});
  }
  return problem;
}

// 60 seeded tiny teams — a face per step with 1–3 steps (up to 6³ pair assignments), with a
// box and 1 step (6 pair sides × 6 faces per vehicle), or a face per interval with 2–3 steps
// and one refinement time (up to 6⁴; with 1 step a swap is infeasible: the side taken at
// each end holds over a whole half) — against the enumeration of every assignment of the
// independent power-basis formulation (reference_obstacles.h): the plan's Σ μ_q J_q equals the
// enumerated optimum to 1e-8 relative (both are exact QP optima in different bases; rounding
// is ~1e-12), and so does the search's bound.
TEST(Team, JointOptimumMatchesExhaustiveEnumeration) {
  std::mt19937 rng(2026);
  int joint = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int kind = trial % 3;
    const Problem problem = random_swap(rng,
                                        kind == 0   ? 1 + trial % 4 % 3
                                        : kind == 1 ? 1
                                                    : 2 + trial % 2,
                                        kind == 2, kind == 1);
    const Plan plan = plan_keyframes(problem, {.feasibility = false});
    const double reference = testing::enumerate_assignments(testing::reference_obstacle_miqp(problem));
    if (!std::isfinite(reference)) {
      EXPECT_EQ(plan.status, PlanStatus::kInfeasible) << trial << ": " << plan.report();
      continue;
    }
    ASSERT_TRUE(plan.ok() || plan.status == PlanStatus::kCollision) << trial << ": " << plan.report();
    ASSERT_TRUE(plan.team);
    EXPECT_NEAR(plan.team->weighted_cost, reference, 1e-8 * reference) << trial << ": " << plan.report();
    if (plan.team->search) {
      ++joint;
      EXPECT_NEAR(plan.team->search->bound, reference, 1e-8 * reference) << trial;
    }
  }
  EXPECT_GT(joint, 45);  // most cases really had to resolve the conflict
}

// The continuous guarantee (a face or side per interval, held at the Bernstein control points
// of the position, or of r_a − r_b, there) on 24 seeded tiny teams with 2–3 steps (up to 6⁴
// pair assignments), a box and 2 steps on every third: the plan's Σ μ_q J_q and the search's bound equal
// the enumerated optimum of the reference's own control points (a Taylor expansion in the
// power basis, reference_obstacles.h) to 1e-8 relative; no plan ends in collision, and every
// pair keeps its rule at 10⁵ times per second — the sampled check's margin is the rule itself
// (a side held at the control points holds everywhere). With the default refinement where the
// restriction binds (search_collisions), the cost is never above the enumerated optimum
// (1e-9) and below it on some swaps, with the same checks.
TEST(Team, ContinuousJointOptimumMatchesExhaustiveEnumeration) {
  std::mt19937 rng(2027);
  int joint = 0, lowered = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const bool box = trial % 3 == 0;
    const Problem problem = random_swap(rng, box ? 2 : 2 + trial % 2, true, box, Guarantee::kContinuous);
    const auto [plan, reference, finer] = testing::plan_against_reference(problem);
    if (!std::isfinite(reference)) {
      EXPECT_EQ(plan.status, PlanStatus::kInfeasible) << trial << ": " << plan.report();
      continue;
    }
    ASSERT_EQ(plan.status, PlanStatus::kOptimal) << trial << ": " << plan.report();
    ASSERT_EQ(finer.status, PlanStatus::kOptimal) << trial << ": " << finer.report();
    ASSERT_TRUE(plan.team);
    EXPECT_NEAR(plan.team->weighted_cost, reference, 1e-8 * reference) << trial << ": " << plan.report();
    if (plan.team->search) {
      ++joint;
      EXPECT_NEAR(plan.team->search->bound, reference, 1e-8 * reference) << trial;
    }
    EXPECT_LE(finer.team->weighted_cost, reference * (1 + 1e-9)) << trial;
    lowered += finer.team->weighted_cost < reference * (1 - 1e-6);
    const Separation rule = separation(problem, 0, 1);
    for (const Plan* checked : {&plan, &finer}) {
      const VehiclePlan &a = checked->vehicles[0], &b = checked->vehicles[1];
      const int samples = static_cast<int>(1e5 * a.end_time());
      double worst = std::numeric_limits<double>::infinity();
      for (int i = 0; i <= samples; ++i) {
        const double t = std::min(a.end_time() * i / samples, a.end_time());
        worst = std::min(worst, separation_slack(rule, a.position(t) - b.position(t)));
      }
      EXPECT_GE(worst, -1e-9) << trial;
      ASSERT_EQ(checked->team->pairs.size(), 1u);
      EXPECT_GE(checked->team->pairs[0].certified_slack, -1e-9) << trial;
      EXPECT_LE(checked->team->pairs[0].certified_slack, worst + 1e-9) << trial;
    }
  }
  EXPECT_GT(joint, 12);
  EXPECT_GT(lowered, 0);
}

// The default rule in closed form (team.h, docs/file-formats.md): boxes 0.55 × 0.55 × 0.10 m
// (Hummingbird) and 0.67 × 0.67 × 0.67·0.10/0.55 m (kQuad1000), margin 0.05 m, one span of
// downwash below a vehicle of similar or larger size; per-pair overrides replace only the
// distances they give, in either order of the pair (1e-15: sums of a few numbers).
TEST(Team, TheDefaultRuleIsTheDocumentedClosedForm) {
  Problem problem =
      scenarios::team({"hummingbird", "hummingbird", "kquad1000"}, {{{0, 0, 1}}, {{3, 0, 1}}, {{0, 3, 1}}},
                      {{{3, 0, 1}}, {{0, 0, 1}}, {{3, 3, 1}}}, 3.0);
  const double hz = 0.10, kz = 0.67 * 0.10 / 0.55, m = 0.05;
  const Separation equal = separation(problem, 0, 1);
  EXPECT_NEAR(equal.horizontal, 0.55 + m, 1e-15);
  EXPECT_NEAR(equal.a_below_b, hz + m + 0.55, 1e-15);
  EXPECT_NEAR(equal.b_below_a, hz + m + 0.55, 1e-15);
  const Separation mixed = separation(problem, 0, 2);  // a Hummingbird, b the kQuad1000
  EXPECT_NEAR(mixed.horizontal, 0.5 * (0.55 + 0.67) + m, 1e-15);
  EXPECT_NEAR(mixed.a_below_b, 0.5 * (hz + kz) + m + 0.67, 1e-15);  // in the kQuad1000's downwash
  EXPECT_NEAR(mixed.b_below_a, 0.5 * (hz + kz) + m, 1e-15);         // larger beneath smaller
  problem.team.separations = {{{"v2", "v0"}, std::nullopt, 0.3, std::nullopt}};
  const Separation overridden = separation(problem, 0, 2);
  EXPECT_EQ(overridden.b_below_a, 0.3);  // "v2 below v0" is b below a for the pair (v0, v2)
  EXPECT_EQ(overridden.a_below_b, mixed.a_below_b);
  EXPECT_EQ(overridden.horizontal, mixed.horizontal);
}

// The pair check's FCL distance against the analytic distance of two world-aligned boxes at
// the reported time (1e-9 m), and (7.10)'s pair term on Fig. 7.7(a): 6 pairs × 9 steps × 6
// sides = 324, Table 7.1's n_b.
TEST(Team, ThePairCheckMatchesTheBoxDistanceAndTable71) {
  const auto read = read_problem_file(SNAPPLAN_EXAMPLES_DIR "/team_fig_7_7a_line_reconfiguration.json");
  ASSERT_TRUE(read.problem);
  const Plan plan = plan_keyframes(*read.problem, {.feasibility = false});
  ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.report();
  EXPECT_EQ(plan.team->n_b_vehicles, 324.0);
  EXPECT_EQ(plan.team->search->n_b, 324.0);
  const Eigen::Vector3d size(0.55, 0.55, 0.10);
  for (const PairSeparation& pair : plan.team->pairs) {
    const size_t a = std::stoul(pair.a.substr(11)) - 1, b = std::stoul(pair.b.substr(11)) - 1;
    const Eigen::Vector3d d =
        plan.vehicles[a].position(pair.distance_time) - plan.vehicles[b].position(pair.distance_time);
    const Eigen::Vector3d gap = (d.cwiseAbs() - size).cwiseMax(0.0);
    EXPECT_NEAR(pair.distance, gap.norm(), 1e-9) << pair.a << "/" << pair.b;
  }
}

// The thesis's face per step on the same Fig. 7.7(a) team lets two Hummingbirds pass through
// each other between the steps: the status says collision and names both and the time —
// never optimal.
TEST(Team, APairThatMeetsBetweenTheStepsIsACollision) {
  auto read = read_problem_file(SNAPPLAN_EXAMPLES_DIR "/team_fig_7_7a_line_reconfiguration.json");
  ASSERT_TRUE(read.problem);
  read.problem->collision.per_interval = false;
  read.problem->collision.guarantee = Guarantee::kSamples;
  read.problem->collision.refine_points = 0;
  const Plan plan = plan_keyframes(*read.problem, {.feasibility = false});
  ASSERT_EQ(plan.status, PlanStatus::kCollision) << plan.report();
  EXPECT_NE(plan.message.find("vehicles \"hummingbird"), std::string::npos) << plan.message;
  EXPECT_NE(plan.message.find("t = "), std::string::npos) << plan.message;
  bool flagged = false;
  for (const PairSeparation& pair : plan.team->pairs) flagged |= pair.collision;
  EXPECT_TRUE(flagged);
}

// A kQuad1000 and a Hummingbird swap along x at one height: the larger one may pass 0.16 m
// beneath the smaller (the reverse needs 0.83 m, side by side 0.66 m), so the optimum stacks
// them with the kQuad1000 below — whichever end it starts from. Two Hummingbirds (0.70 m
// one above the other, 0.60 m side by side) pass side by side instead: out of each other's
// column at every sample where they overlap horizontally.
TEST(Team, TheDownwashRuleDecidesWhoPassesBeneath) {
  for (const bool big_first : {true, false}) {
    Problem problem =
        scenarios::team({big_first ? "kquad1000" : "hummingbird", big_first ? "hummingbird" : "kquad1000"},
                        {{{0, 0, 1.5}}, {{3, 0.05, 1.5}}}, {{{3, 0, 1.5}}, {{0, 0.05, 1.5}}}, 3.0);
    const Plan plan = plan_keyframes(problem, {.feasibility = false});
    ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.report();
    const size_t big = big_first ? 0 : 1, small = 1 - big;
    const Eigen::Vector3d p_big = plan.vehicles[big].position(1.5),
                          p_small = plan.vehicles[small].position(1.5);
    EXPECT_LT(p_big.z() + 0.15, p_small.z()) << "the larger vehicle passes beneath the smaller";
    EXPECT_LT(std::abs(p_big.y() - p_small.y()), 0.66);
  }
  Problem equal = scenarios::team({"hummingbird", "hummingbird"}, {{{0, 0, 1.5}}, {{3, 0.05, 1.5}}},
                                  {{{3, 0, 1.5}}, {{0, 0.05, 1.5}}}, 3.0);
  const Plan plan = plan_keyframes(equal, {.feasibility = false});
  ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.report();
  for (double t = 0.0; t <= 3.0; t += 1e-3) {
    const Eigen::Vector3d d = plan.vehicles[0].position(t) - plan.vehicles[1].position(t);
    if (std::max(std::abs(d.x()), std::abs(d.y())) < 0.6 - 1e-3) {
      EXPECT_GT(std::abs(d.z()), 0.7 - 1e-3) << t;
    }
  }
  EXPECT_LT(std::abs(plan.vehicles[0].position(1.5).z() - plan.vehicles[1].position(1.5).z()), 0.3);
}

// §7.3.1 on 10 seeded swaps: raising μ of vehicle 0 (1, 2, 4, 8) never increases its own
// cost and never decreases the other's (an exchange argument on two global optima; 1e-9
// relative for the optimality gap and rounding).
TEST(Team, AHeavierWeightNeverCostsTheVehicleMore) {
  std::mt19937 rng(7);
  int moved = 0;
  for (int trial = 0; trial < 10; ++trial) {
    Problem problem = random_swap(rng, 3, true, false);
    double own = INFINITY, other = 0.0;
    for (const double weight : {1.0, 2.0, 4.0, 8.0}) {
      problem.vehicles[0].weight = weight;
      problem.vehicles[1].weight = 1.0;
      const Plan plan = plan_keyframes(problem, {.feasibility = false});
      ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.report();
      const double j0 = plan.vehicles[0].cost, j1 = plan.vehicles[1].cost;
      EXPECT_LE(j0, own * (1 + 1e-9)) << trial << " at weight " << weight;
      EXPECT_GE(j1, other * (1 - 1e-9)) << trial << " at weight " << weight;
      moved += j0 < own * (1 - 1e-6);
      own = j0;
      other = j1;
    }
  }
  EXPECT_GT(moved, 10);  // the weight really shifted the burden
}

// Every team example returns a plan whose every pair keeps its rule along the whole flight:
// resampled here every millisecond (not trusting the report), the rule's slack stays above
// −1 mm and matches the report's smallest slack within 1 mm; the FCL distance is certified
// positive.
TEST(Team, EveryTeamExampleKeepsItsSeparationsEverywhere) {
  for (const char* name :
       {"team_swap", "team_fig_7_3_three_through_a_gap", "team_fig_7_5_large_beneath_small",
        "team_fig_7_7a_line_reconfiguration", "team_fig_7_7b_heterogeneous_line"}) {
    const auto read = read_problem_file(std::string(SNAPPLAN_EXAMPLES_DIR) + "/" + name + ".json");
    ASSERT_TRUE(read.problem) << name;
    const Problem& problem = *read.problem;
    const Plan plan = plan_keyframes(problem, {.feasibility = false});
    ASSERT_EQ(plan.status, PlanStatus::kOptimal) << name << ": " << plan.report();
    ASSERT_TRUE(plan.team && plan.team->joint) << name;
    size_t p = 0;
    for (size_t a = 0; a < problem.vehicles.size(); ++a)
      for (size_t b = a + 1; b < problem.vehicles.size(); ++b, ++p) {
        const PairSeparation& pair = plan.team->pairs.at(p);
        EXPECT_FALSE(pair.collision) << name;
        EXPECT_GT(pair.distance_bound, 0.0) << name << " " << pair.a << "/" << pair.b;
        const Separation rule = separation(problem, a, b);
        double smallest = INFINITY;
        for (double t = 0.0; t <= plan.vehicles[a].end_time(); t += 1e-3)
          smallest = std::min(
              smallest, separation_slack(rule, plan.vehicles[a].position(t) - plan.vehicles[b].position(t)));
        EXPECT_GT(smallest, -1e-3) << name << " " << pair.a << "/" << pair.b;
        EXPECT_NEAR(smallest, pair.slack, 1e-3) << name;
      }
  }
}

// Vehicles with different keyframe times and segment counts: a Hummingbird with two
// segments over 0..3 s and one with one segment over 0.5..4 s cross; the rule holds at the
// union of their steps while both fly (0.5..3 s) and is checked there: the pair's report
// spans exactly that overlap, and resampled every millisecond the rule keeps within 1 mm.
TEST(Team, VehiclesWithDifferentTimesAreSeparatedWhileBothFly) {
  Problem problem = scenarios::with_rest_ends(
      {scenarios::point(0, 0, 0, 1), scenarios::point(1.5, 1.5, 0.2, 1), scenarios::point(3, 3, 0, 1)});
  Problem other =
      scenarios::with_rest_ends({scenarios::point(0.5, 3, 0.1, 1), scenarios::point(4, 0, 0.1, 1)});
  other.vehicles[0].id = "other";
  problem.vehicles.push_back(other.vehicles[0]);
  problem.collision.steps_per_segment = 6;
  const Plan plan = plan_keyframes(problem, {.feasibility = false});
  ASSERT_EQ(plan.status, PlanStatus::kOptimal) << plan.report();
  ASSERT_TRUE(plan.team && plan.team->joint) << plan.report();
  ASSERT_EQ(plan.team->pairs.size(), 1u);
  const PairSeparation& pair = plan.team->pairs[0];
  EXPECT_EQ(pair.samples - 1, static_cast<int>(std::lround(2.5 / pair.spacing)));
  const Separation rule = separation(problem, 0, 1);
  double smallest = INFINITY;
  for (double t = 0.5; t <= 3.0; t += 1e-3)
    smallest = std::min(smallest,
                        separation_slack(rule, plan.vehicles[0].position(t) - plan.vehicles[1].position(t)));
  EXPECT_GT(smallest, -1e-3);
  EXPECT_NEAR(smallest, pair.slack, 1e-3);
  // Time-scaled by 2 about the earliest start (0 s): the later vehicle starts at 1 s, and the
  // pair's relative position at 2t is its old one at t (1e-12 m), its report's times doubled.
  const Plan slow = time_scaled(plan, 2.0);
  EXPECT_NEAR(slow.vehicles[1].start_time(), 1.0, 1e-12);
  for (double t = 0.5; t <= 3.0; t += 0.25)
    EXPECT_LT(((slow.vehicles[0].position(2 * t) - slow.vehicles[1].position(2 * t)) -
               (plan.vehicles[0].position(t) - plan.vehicles[1].position(t)))
                  .norm(),
              1e-12);
  EXPECT_EQ(slow.team->pairs[0].slack_time, 2 * pair.slack_time);
}

// Fitting a team to its limits slows every vehicle by the same factor, the team's largest,
// about the common start: a swap in 1 s (too fast for a Hummingbird) comes back feasible,
// every vehicle with the same applied time scale, the pair still separated (its smallest
// slack, a distance, is the same at the scaled times to 1e-9 m).
TEST(Team, FittingATeamToItsLimitsSlowsItTogether) {
  auto read = read_problem_file(SNAPPLAN_EXAMPLES_DIR "/team_swap.json");
  ASSERT_TRUE(read.problem);
  Problem problem = *read.problem;
  for (Vehicle& vehicle : problem.vehicles) vehicle.keyframes.back().time = 1.0;
  const Plan fast = plan_keyframes(problem, {.feasibility = false});
  const Plan fitted = plan_keyframes(problem, {.fit_limits = true});
  ASSERT_EQ(fast.status, PlanStatus::kOptimal) << fast.report();
  ASSERT_EQ(fitted.status, PlanStatus::kOptimal) << fitted.report();
  const double alpha = fitted.vehicles[0].feasibility->applied_time_scale;
  EXPECT_GT(alpha, 1.0);
  for (const VehiclePlan& vehicle : fitted.vehicles) {
    EXPECT_EQ(vehicle.feasibility->applied_time_scale, alpha);
    EXPECT_EQ(vehicle.feasibility->verdict, Verdict::kFeasible);
    EXPECT_NEAR(vehicle.end_time(), alpha, 1e-12);
  }
  EXPECT_FALSE(fitted.team->pairs[0].collision);
  EXPECT_NEAR(fitted.team->pairs[0].slack, fast.team->pairs[0].slack, 1e-9);
}

// Bad team input is named with its path: a non-positive weight, a rule naming an unknown
// vehicle or one twice, keyframes that break a rule at a common fixed time (which pair and
// when), and more (pair, step) combinations than team.max_pair_steps.
TEST(Team, BadTeamInputIsNamed) {
  const std::string vehicles = R"("vehicles": [
    {"id": "a", "keyframes": [{"t": 0, "position": [0, 0, 1]}, {"t": 3, "position": [3, 0, 1]}]},
    {"id": "b", "keyframes": [{"t": 0, "position": [3, 0, 1]}, {"t": 3, "position": [0, 0, 1]}]}])";
  auto errors = [&](const std::string& extra, const std::string& own_vehicles = "") {
    const auto read = read_problem_text(R"({"format": "snapplan.problem/1", )" + extra +
                                        (own_vehicles.empty() ? vehicles : own_vehicles) + "}");
    EXPECT_FALSE(read.problem);
    std::string all;
    for (const ValidationError& e : read.errors) all += to_string(e) + "\n";
    return all;
  };
  EXPECT_NE(errors("", R"("vehicles": [{"id": "a", "weight": 0, "keyframes": [{"t": 0, "position": [0, 0, 1]},
              {"t": 3, "position": [3, 0, 1]}]}])")
                .find("vehicles[0].weight"),
            std::string::npos);
  EXPECT_NE(errors(R"("team": {"separations": [{"vehicles": ["a", "c"], "horizontal": 1}]}, )")
                .find("team.separations[0].vehicles[1]: unknown vehicle \"c\""),
            std::string::npos);
  EXPECT_NE(
      errors(R"("team": {"separations": [{"vehicles": ["a", "a"]}]}, )").find("team.separations[0].vehicles"),
      std::string::npos);
  const std::string close = errors("", R"("vehicles": [
    {"id": "a", "keyframes": [{"t": 0, "position": [0, 0, 1]}, {"t": 3, "position": [3, 0, 1]}]},
    {"id": "b", "keyframes": [{"t": 0, "position": [0.3, 0, 1]}, {"t": 3, "position": [0, 0, 1]}]}])");
  EXPECT_NE(close.find("vehicles[0].keyframes[0].position: at t = 0 s vehicles \"a\" and \"b\" are closer"),
            std::string::npos)
      << close;
  EXPECT_NE(errors(R"("team": {"max_pair_steps": 10}, )").find("team.max_pair_steps"), std::string::npos);
  EXPECT_NE(errors(R"("team": {"downwash": -1}, )").find("team.downwash"), std::string::npos);
  // Planned on their own, the same swap with team.joint false meets at the middle: allowed.
  const auto independent =
      read_problem_text(R"({"format": "snapplan.problem/1", "team": {"joint": false}, )" + vehicles + "}");
  ASSERT_TRUE(independent.problem);
  const Plan plan = plan_keyframes(*independent.problem, {.feasibility = false});
  EXPECT_EQ(plan.status, PlanStatus::kOptimal);
  EXPECT_FALSE(plan.team);
}

}  // namespace
}  // namespace snapplan::planner
