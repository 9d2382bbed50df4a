// Plan files: bit-exact round trip, monomial export against the Legendre evaluation, and bad
// plan files rejected with their paths.
#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"
#include "test_problems.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sstream>

namespace snapplan::planner {
namespace {

TEST(PlanFile, RoundTripIsBitExact) {
  const Plan plan = test_problems::two_vehicle_plan();
  ASSERT_TRUE(plan.ok());
  const PlanReadResult read = read_plan_text(write_plan_text(plan));
  ASSERT_TRUE(read.plan) << to_string(read.errors.at(0));
  ASSERT_EQ(read.plan->vehicles.size(), 2u);
  EXPECT_EQ(read.plan->status, PlanStatus::kOptimal);
  EXPECT_EQ(read.plan->cost, plan.cost);
  for (size_t v = 0; v < 2; ++v) {
    EXPECT_EQ(read.plan->vehicles[v].id, plan.vehicles[v].id);
    EXPECT_EQ(read.plan->vehicles[v].model, plan.vehicles[v].model);
    for (int axis = 0; axis < kAxisCount; ++axis) {
      const auto& a = plan.vehicles[v].axes[axis];
      const auto& b = read.plan->vehicles[v].axes[axis];
      EXPECT_EQ(a.knots(), b.knots());
      for (int w = 0; w < a.segment_count(); ++w) EXPECT_EQ(a.coefficients(w), b.coefficients(w));
    }
  }
}

// Everything a plan file holds about a vehicle beyond its polynomials — inline parameters,
// the feasibility report, the §6.3.3 safety checks with a fallback — reads back to a plan
// that writes the same text (which compares every field, numbers to the last bit); an
// unsafe plan too.
TEST(PlanFile, ReportsAndParametersRoundTrip) {
  for (const double threshold : {3.0, 0.1}) {
    const auto problem = read_problem_text(R"({"format": "snapplan.problem/1",
      "vehicles": [{"id": "quad", "parameters": {"mass": 0.5, "inertia": [0.004, 0.004, 0.006],
                    "collision_box": [0.5, 0.5, 0.1]}, "safety": {"acceleration": )" +
                                           std::to_string(threshold) + R"(},
                    "keyframes": [{"t": 0.0, "position": [0,0,1]},
                                  {"t": 2.0, "position": [2,0,1], "velocity": [4, 0, 0]}]}]})");
    ASSERT_TRUE(problem.problem) << to_string(problem.errors.at(0));
    const Plan plan = plan_keyframes(*problem.problem, {.fit_limits = true});
    ASSERT_EQ(plan.status, threshold > 1 ? PlanStatus::kOptimal : PlanStatus::kUnsafe) << plan.report();
    ASSERT_TRUE(plan.vehicles[0].safety && plan.vehicles[0].safety->fallback && plan.vehicles[0].feasibility);
    const std::string text = write_plan_text(plan);
    const PlanReadResult read = read_plan_text(text);
    ASSERT_TRUE(read.plan) << to_string(read.errors.at(0));
    EXPECT_EQ(write_plan_text(*read.plan), text);
    EXPECT_EQ(read.plan->vehicles[0].parameters.mass, 0.5);
  }
}

// A plan around obstacles — with its obstacle search and clearance report — reads back to
// a plan that writes the same text; so does a colliding one (kept for diagnosis).
TEST(PlanFile, ObstacleReportsRoundTrip) {
  for (const int steps : {60, 12}) {
    auto read = read_problem_file(SNAPPLAN_EXAMPLES_DIR "/obstacles_wall_and_pillar.json");
    ASSERT_TRUE(read.problem) << to_string(read.errors.at(0));
    read.problem->collision.steps_per_segment = steps;
    read.problem->collision.refine_points = 0;  // the thesis's face per step: 12 clip the wall
    read.problem->collision.per_interval = false;
    read.problem->collision.guarantee = Guarantee::kSamples;
    const Plan plan = plan_keyframes(*read.problem);
    ASSERT_EQ(plan.status, steps == 60 ? PlanStatus::kOptimal : PlanStatus::kCollision) << plan.report();
    ASSERT_TRUE(plan.vehicles[0].obstacle_search && plan.vehicles[0].clearance);
    const std::string text = write_plan_text(plan);
    const PlanReadResult back = read_plan_text(text);
    ASSERT_TRUE(back.plan) << to_string(back.errors.at(0));
    EXPECT_EQ(write_plan_text(*back.plan), text);
  }
}

// The monomial export, evaluated by Horner in local time as a consumer would, agrees with
// the Legendre evaluation (relative 1e-12 of the position scale).
TEST(PlanFile, MonomialExportAgreesWithLegendreEvaluation) {
  const Plan plan = test_problems::two_vehicle_plan();
  const auto document = nlohmann::json::parse(write_plan_text(plan, {.monomial = true}));
  const auto& segments = document["vehicles"][0]["segments"];
  for (size_t w = 0; w < segments.size(); ++w) {
    const double t0 = segments[w]["t0"], t1 = segments[w]["t1"];
    for (int axis = 0; axis < kAxisCount; ++axis) {
      const std::vector<double> a = segments[w]["monomial"][axis_name(axis)];
      for (double u : {0.0, 0.3, 0.9, 1.0}) {
        const double s = u * (t1 - t0);
        double horner = 0.0;
        for (size_t j = a.size(); j-- > 0;) horner = horner * s + a[j];
        EXPECT_NEAR(horner, plan.vehicles[0].axes[axis].evaluate_segment(static_cast<int>(w), s, 0),
                    1e-12 * 3);
      }
    }
  }
}

// A third party evaluates a plan file from the documented convention alone (file JSON, the
// standard library's std::legendre, and Cauchy's formula for repeated integration,
// (Jᵏf)(τ) = 1/(k−1)! ∫_{−1}^{τ} (τ−u)^{k−1} f(u) du, by 40-point Gauss–Legendre, exact
// for these polynomial integrands): it matches our evaluation to 1e-12 of the scale.
TEST(PlanFile, ThirdPartyEvaluationFromTheDocumentedConvention) {
  const Plan plan = test_problems::two_vehicle_plan();
  const auto document = nlohmann::json::parse(write_plan_text(plan));
  const int n = document["basis"]["coefficients"];
  std::vector<double> nodes, weights;
  gauss_legendre(40, nodes, weights);
  auto repeated_integral = [&](int p, int k, double tau) {  // (Jᵏ L_p)(τ)
    double sum = 0.0;
    for (size_t q = 0; q < nodes.size(); ++q) {
      const double u = -1.0 + 0.5 * (tau + 1.0) * (nodes[q] + 1.0);
      sum += 0.5 * (tau + 1.0) * weights[q] * std::pow(tau - u, k - 1) * std::legendre(p, u);
    }
    return sum / std::tgamma(k);
  };
  for (const auto& vehicle : document["vehicles"]) {
    const VehiclePlan& ours = plan.vehicles[&vehicle - &document["vehicles"][0]];
    for (const auto& segment : vehicle["segments"]) {
      const double t0 = segment["t0"], t1 = segment["t1"], T = t1 - t0;
      for (int axis = 0; axis < kAxisCount; ++axis) {
        const int k = axis == 3 ? document["basis"]["yaw_minimize_derivative"].get<int>()
                                : document["basis"]["minimize_derivative"].get<int>();
        const std::vector<double> c = segment[axis_name(axis)];
        for (double fraction : {0.0, 0.25, 0.6, 1.0}) {
          const double s = fraction * T, tau = 2.0 * s / T - 1.0;
          double x = 0.0;
          for (int p = 0; p < n - k; ++p) x += c[p] * std::pow(T / 2, k) * repeated_integral(p, k, tau);
          for (int j = 0; j < k; ++j) x += c[n - k + j] * std::pow(s, j);
          EXPECT_NEAR(x, ours.axes[axis].evaluate(t0 + s), 1e-12 * 3.0) << axis_name(axis) << " t " << t0 + s;
        }
      }
    }
  }
}

// Every report field set to its own distinct value: the file holds each under its documented
// name (docs/file-formats.md) — which a write-then-read round trip alone cannot show, since a
// name given to the wrong member reads back into that member — and reads back to the same
// text.
TEST(PlanFile, EveryFieldIsWrittenUnderItsName) {
  Plan plan = test_problems::two_vehicle_plan();
  ASSERT_TRUE(plan.ok());
  plan.status = PlanStatus::kFeasible;
  plan.message = "m";
  plan.errors = {{"p", "r"}};
  plan.cost = 1.5;
  plan.yaw_cost = 2.5;
  plan.solve_time_s = 3.5;
  SolveStatistics& st = plan.statistics;
  st = {.variables = 11,
        .constraints = 12,
        .factorizations = 13,
        .refinement_steps = 14,
        .kkt_residual = 15.5,
        .inequalities = 16,
        .active_constraints = 17,
        .qp_iterations = 18,
        .reused_solutions = 19,
        .qp_solver = QpSolverKind::kBranchAndBound};
  VehiclePlan& v = plan.vehicles[0];
  v.cost = 21.5;
  v.yaw_cost = 22.5;
  v.constraint_violation = {
      .corridor = 23.5, .polytope = 24.5, .derivative_bound = 25.5, .motion_limit = 26.5};
  v.obstacle_search = ObstacleSearch{.status = solvers::SearchStatus::kFeasible,
                                     .n_c = 31,
                                     .n_b = 32.5,
                                     .face_binaries = 33,
                                     .disjunctions = 34,
                                     .disjunctions_used = 35,
                                     .rounds = 36,
                                     .refined = 57,
                                     .guarantee = Guarantee::kSamples,
                                     .steps_per_segment = 58,
                                     .split_intervals = 71,
                                     .split_rounds = 72,
                                     .nodes = 37,
                                     .qp_iterations = 38,
                                     .incumbents = 39,
                                     .time_to_first_s = 40.5,
                                     .time_to_optimal_s = 41.5,
                                     .time_s = 42.5,
                                     .cost = 43.5,
                                     .bound = 44.5,
                                     .gap = 45.5};
  v.clearance = ClearanceReport{.shape = geometry::VehicleShape::kCylinder,
                                .clearance = 51.5,
                                .lower_bound = 52.5,
                                .certified = 52.75,
                                .time = 53.5,
                                .obstacle = "o",
                                .collision = true,
                                .collision_time = 54.5,
                                .collision_obstacle = "c",
                                .samples = 55,
                                .spacing = 56.5};
  plan.team =
      TeamReport{.joint = true,
                 .search = v.obstacle_search,
                 .n_b_obstacles = 61.5,
                 .n_b_vehicles = 62.5,
                 .pair_steps = 63,
                 .refined_steps = 64,
                 .weighted_cost = 65.5,
                 .pairs = {PairSeparation{.a = "a",
                                          .b = "b",
                                          .rule = {.horizontal = 66.5, .a_below_b = 67.5, .b_below_a = 68.5},
                                          .distance = 69.5,
                                          .distance_time = 70.5,
                                          .distance_bound = 71.5,
                                          .slack = 72.5,
                                          .slack_time = 73.5,
                                          .slack_bound = 74.5,
                                          .certified_slack = 74.75,
                                          .collision = true,
                                          .samples = 75,
                                          .spacing = 76.5}}};
  const nlohmann::json file = nlohmann::json::parse(write_plan_text(plan));
  const nlohmann::json expected_pair = {
      {"a", "a"},
      {"b", "b"},
      {"rule", {{"horizontal", 66.5}, {"a_below_b", 67.5}, {"b_below_a", 68.5}}},
      {"distance", 69.5},
      {"distance_t", 70.5},
      {"distance_bound", 71.5},
      {"slack", 72.5},
      {"slack_t", 73.5},
      {"slack_bound", 74.5},
      {"certified_slack", 74.75},
      {"collision", true},
      {"samples", 75},
      {"spacing", 76.5}};
  EXPECT_EQ(file["team"]["pairs"][0], expected_pair);
  EXPECT_EQ(file["team"]["search"], file["vehicles"][0]["obstacle_search"]);
  const nlohmann::json expected_team = {{"joint", true},         {"search", file["team"]["search"]},
                                        {"n_b_obstacles", 61.5}, {"n_b_vehicles", 62.5},
                                        {"pair_steps", 63},      {"refined_steps", 64},
                                        {"weighted_cost", 65.5}, {"pairs", {expected_pair}}};
  EXPECT_EQ(file["team"], expected_team);
  EXPECT_EQ(file["status"], "feasible");
  EXPECT_EQ(file["message"], "m");
  EXPECT_EQ(file["errors"][0]["path"], "p");
  EXPECT_EQ(file["errors"][0]["reason"], "r");
  EXPECT_EQ(file["cost"], 1.5);
  EXPECT_EQ(file["yaw_cost"], 2.5);
  EXPECT_EQ(file["solve_time_s"], 3.5);
  const nlohmann::json expected_statistics = {{"variables", 11},          {"constraints", 12},
                                              {"factorizations", 13},     {"refinement_steps", 14},
                                              {"kkt_residual", 15.5},     {"inequalities", 16},
                                              {"active_constraints", 17}, {"qp_iterations", 18},
                                              {"reused_solutions", 19},   {"qp_solver", "branch_and_bound"}};
  EXPECT_EQ(file["statistics"], expected_statistics);
  const nlohmann::json& vehicle = file["vehicles"][0];
  EXPECT_EQ(vehicle["cost"], 21.5);
  EXPECT_EQ(vehicle["yaw_cost"], 22.5);
  const nlohmann::json expected_violation = {
      {"corridor", 23.5}, {"polytope", 24.5}, {"derivative_bound", 25.5}, {"motion_limit", 26.5}};
  EXPECT_EQ(vehicle["constraint_violation"], expected_violation);
  const nlohmann::json expected_search = {{"status", "feasible"},
                                          {"n_c", 31},
                                          {"n_b", 32.5},
                                          {"face_binaries", 33},
                                          {"disjunctions", 34},
                                          {"disjunctions_used", 35},
                                          {"rounds", 36},
                                          {"refined", 57},
                                          {"guarantee", "samples"},
                                          {"steps_per_segment", 58},
                                          {"split_intervals", 71},
                                          {"split_rounds", 72},
                                          {"nodes", 37},
                                          {"qp_iterations", 38},
                                          {"incumbents", 39},
                                          {"time_to_first_s", 40.5},
                                          {"time_to_optimal_s", 41.5},
                                          {"time_s", 42.5},
                                          {"cost", 43.5},
                                          {"bound", 44.5},
                                          {"gap", 45.5}};
  EXPECT_EQ(vehicle["obstacle_search"], expected_search);
  const nlohmann::json expected_clearance = {{"shape", "cylinder"},
                                             {"clearance", 51.5},
                                             {"lower_bound", 52.5},
                                             {"certified", 52.75},
                                             {"t", 53.5},
                                             {"obstacle", "o"},
                                             {"collision", true},
                                             {"collision_time", 54.5},
                                             {"collision_obstacle", "c"},
                                             {"samples", 55},
                                             {"spacing", 56.5}};
  EXPECT_EQ(vehicle["clearance"], expected_clearance);
  // And back: the same text, so every value above reads into the member it came from.
  const std::string text = write_plan_text(plan);
  const PlanReadResult read = read_plan_text(text);
  ASSERT_TRUE(read.plan) << to_string(read.errors.at(0));
  EXPECT_EQ(write_plan_text(*read.plan), text);
  EXPECT_EQ(read.plan->vehicles[0].obstacle_search->bound, 44.5);
  EXPECT_EQ(read.plan->vehicles[0].clearance->lower_bound, 52.5);
  EXPECT_EQ(read.plan->statistics.qp_solver, QpSolverKind::kBranchAndBound);
}

TEST(PlanFile, BadPlanFilesNameTheField) {
  nlohmann::json document = nlohmann::json::parse(write_plan_text(test_problems::two_vehicle_plan()));
  auto first_error = [](const nlohmann::json& d) {
    const auto read = read_plan_text(d.dump());
    EXPECT_FALSE(read.plan);
    return read.errors.empty() ? ValidationError{} : read.errors.front();
  };
  auto bad = document;
  bad["format"] = "snapplan.plan/0";
  EXPECT_EQ(first_error(bad).path, "format");
  bad = document;
  bad["vehicles"][0]["segments"][1]["x"].erase(0);
  EXPECT_EQ(first_error(bad).path, "vehicles[0].segments[1].x");
  bad = document;
  bad["vehicles"][0]["segments"][1]["t0"] = 1.4;
  EXPECT_EQ(first_error(bad).path, "vehicles[0].segments[1].t0");
  bad = document;
  bad["basis"]["coefficients"] = 3;
  EXPECT_EQ(first_error(bad).path, "basis");
  bad = document;
  bad["vehicles"][0]["segments"][0]["y"][2] = "one";
  EXPECT_EQ(first_error(bad).path, "vehicles[0].segments[0].y[2]");
}

}  // namespace
}  // namespace snapplan::planner
