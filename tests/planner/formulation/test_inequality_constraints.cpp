// Inequality-constrained keyframe problems (thesis §6.2.1 corridors; polytopes; derivative
// bounds): our dual active-set QP against Ipopt, constraints held at samples, the dense
// post-check against brute force, infeasibility named, and the file format's errors.
#include "scenarios.h"
#include "snapplan/planner/analysis/plan_scaling.h"
#include "snapplan/planner/formulation/inequality_constraints.h"
#include "snapplan/planner/formulation/joint_position_qp.h"
#include "snapplan/planner/formulation/nondimensional.h"
#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/validation.h"
#include "snapplan/planner/polynomial/polynomial_scaling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace snapplan::planner {
namespace {

using scenarios::figure_6_1;
using scenarios::point;
using scenarios::three_hoops;

Problem vehicle_problem(std::vector<Keyframe> keyframes) {
  return scenarios::with_rest_ends(std::move(keyframes));
}

// Worst corridor distance ‖δ(t)‖∞ − d on a segment by brute force (2001 points, ends included).
double brute_force_corridor_excess(const VehiclePlan& plan, const Problem& problem,
                                   const Corridor& corridor) {
  const auto& keyframes = problem.vehicles[0].keyframes;
  Eigen::Vector3d start, end;
  for (int a = 0; a < 3; ++a) {
    start[a] = *keyframes[corridor.segment].fixed[a][0];
    end[a] = *keyframes[corridor.segment + 1].fixed[a][0];
  }
  const Eigen::Vector3d tangent = (end - start).normalized();
  double worst = -INFINITY;
  const double t0 = keyframes[corridor.segment].time, t1 = keyframes[corridor.segment + 1].time;
  for (int j = 0; j <= 2000; ++j) {
    const double t = t0 + (t1 - t0) * j / 2000.0;
    Eigen::Vector3d r;
    for (int a = 0; a < 3; ++a) r[a] = plan.axes[a].evaluate_segment(corridor.segment, t - t0, 0);
    const Eigen::Vector3d delta = (r - start) - (r - start).dot(tangent) * tangent;
    worst = std::max(worst, delta.lpNorm<Eigen::Infinity>() - corridor.half_width);
  }
  return worst;
}

TEST(Corridors, Figure61HoldsAtSamplesAndAgreesWithIpopt) {
  Problem free_problem = figure_6_1();
  free_problem.vehicles[0].corridors.clear();
  const Plan free_plan = plan_keyframes(free_problem);
  ASSERT_TRUE(free_plan.ok());
  const Corridor corridor = figure_6_1().vehicles[0].corridors[0];
  // The unconstrained trajectory leaves the corridor, so the constraint matters.
  EXPECT_GT(brute_force_corridor_excess(free_plan.vehicles[0], free_problem, corridor), 0.02);

  const Plan plan = plan_keyframes(figure_6_1());
  ASSERT_TRUE(plan.ok()) << plan.report();
  EXPECT_GT(plan.cost, free_plan.cost);
  EXPECT_GT(plan.statistics.active_constraints, 0);
  // Held at every sample (1e-9 m)…
  const Problem problem = figure_6_1();
  const auto& keyframes = problem.vehicles[0].keyframes;
  for (const PointConstraint& p : point_constraints(problem.vehicles[0], 0))
    for (double t : constraint_sample_times(keyframes[1].time, keyframes[2].time, p.samples)) {
      double g = -p.bound;
      for (int a = 0; a < 3; ++a) g += p.weights[a] * plan.vehicles[0].axes[a].evaluate(t);
      EXPECT_LE(g, 1e-9) << p.side << " t " << t;
    }
  // …and the dense check reports what brute force finds between them (to 1e-4 m: 400 vs
  // 2001 points on a 1.5 s segment).
  const double brute = std::max(0.0, brute_force_corridor_excess(plan.vehicles[0], figure_6_1(), corridor));
  ASSERT_TRUE(plan.vehicles[0].constraint_violation.corridor);
  EXPECT_NEAR(*plan.vehicles[0].constraint_violation.corridor, brute, 1e-4);

  const Plan ipopt = plan_keyframes(figure_6_1(), {.backend = QpBackend::kIpopt});
  ASSERT_TRUE(ipopt.ok()) << ipopt.report();
  EXPECT_NEAR(ipopt.cost, plan.cost, 1e-6 * plan.cost);
}

// The dense check travels with the plan: written, read back, and through time scaling, which
// keeps the path (corridor check unchanged) but not derivative bounds (check dropped, said).
TEST(Corridors, ViolationReportSurvivesFilesAndScaling) {
  Problem problem = figure_6_1();
  DerivativeBound bound;
  bound.max[0] = 5.0;
  problem.vehicles[0].bounds.push_back(bound);
  const Plan plan = plan_keyframes(problem);
  ASSERT_TRUE(plan.ok()) << plan.report();
  const PlanReadResult read = read_plan_text(write_plan_text(plan));
  ASSERT_TRUE(read.plan) << to_string(read.errors.at(0));
  const ConstraintViolations& original = plan.vehicles[0].constraint_violation;
  const ConstraintViolations& reread = read.plan->vehicles[0].constraint_violation;
  EXPECT_EQ(reread.corridor, original.corridor);
  EXPECT_EQ(reread.derivative_bound, original.derivative_bound);
  EXPECT_FALSE(reread.polytope);
  const Plan slower = time_scaled(*read.plan, 2.0);
  EXPECT_EQ(slower.vehicles[0].constraint_violation.corridor, original.corridor);
  EXPECT_FALSE(slower.vehicles[0].constraint_violation.derivative_bound);
  EXPECT_NE(slower.message.find("derivative bounds and motion limits were not re-checked"),
            std::string::npos);
}

// Three hoops (tests/support/scenarios.h).
TEST(Corridors, ThreeHoopsAgreesWithIpopt) {
  const Problem problem = three_hoops();
  const Plan ours = plan_keyframes(problem);
  const Plan ipopt = plan_keyframes(problem, {.backend = QpBackend::kIpopt});
  ASSERT_TRUE(ours.ok()) << ours.report();
  ASSERT_TRUE(ipopt.ok()) << ipopt.report();
  EXPECT_NEAR(ours.cost, ipopt.cost, 1e-6 * ours.cost);
  EXPECT_LT(ours.statistics.kkt_residual, 1e-9);
}

// 40 seeded random problems with corridors, polytopes (boxes around segments) and velocity
// bounds: the two QP solvers agree on cost (1e-6 relative) and trajectory (1e-5 of scale).
TEST(Corridors, RandomProblemsAgreeWithIpopt) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> position(-2.0, 2.0), width(0.05, 0.4), unit(0.0, 1.0);
  int optimal = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int segments = 2 + trial % 3;
    std::vector<Keyframe> keyframes;
    for (int i = 0; i <= segments; ++i)
      keyframes.push_back(point(1.2 * i, position(rng), position(rng), 1 + 0.3 * position(rng)));
    Problem problem = vehicle_problem(keyframes);
    Vehicle& vehicle = problem.vehicles[0];
    // The two solvers on the same rows: at samples (continuous refinement decides its rows
    // from each solver's own optimum; tests/planner/formulation/test_joint_position_qp.cpp checks those).
    vehicle.corridors.push_back({trial % segments, width(rng), 6, Guarantee::kSamples});
    if (trial % 2 == 0)  // a box around the last segment, 0.3 m beyond its keyframes
      vehicle.polytopes.push_back(
          scenarios::box_around_segment(keyframes, segments - 1, 0.3, Guarantee::kSamples));
    const Plan free_plan = plan_keyframes(problem);
    ASSERT_TRUE(free_plan.ok());
    double peak = 0.0;
    for (double t = 0.0; t <= keyframes.back().time; t += 0.01)
      peak = std::max(peak, std::abs(free_plan.vehicles[0].axes[0].evaluate(t, 1)));
    DerivativeBound bound;
    bound.guarantee = Guarantee::kSamples;
    bound.max[0] = 0.8 * peak;
    bound.min[0] = -0.8 * peak;
    vehicle.bounds.push_back(bound);
    const Plan ours = plan_keyframes(problem);
    const Plan ipopt = plan_keyframes(problem, {.backend = QpBackend::kIpopt});
    ASSERT_EQ(ours.status, ipopt.status) << "trial " << trial << "\n" << ours.report() << ipopt.report();
    if (!ours.ok()) continue;
    ++optimal;
    EXPECT_NEAR(ours.cost, ipopt.cost, 1e-6 * ours.cost) << trial;
    for (int a = 0; a < 3; ++a)
      for (double t = 0.0; t <= keyframes.back().time; t += 0.1)
        EXPECT_NEAR(ours.vehicles[0].axes[a].evaluate(t), ipopt.vehicles[0].axes[a].evaluate(t), 1e-5 * 3.0)
            << trial;
    EXPECT_LT(ours.statistics.kkt_residual, 1e-9) << trial;
  }
  EXPECT_GE(optimal, 30);
}

// The min-snap cost Σ_a ∫‖r_a⁽⁴⁾‖² is invariant under rotations of space, and a polytope
// {A p ≤ b} rotates to {A Rᵀ p ≤ b}: the optimal cost of a problem whose axes are coupled
// by a tilted polytope face, with spans of very different size per axis (x 20 m, y 0.5 m),
// must not change when the whole problem is rotated (1e-8 relative). An independent check
// that the joint QP weighs the axes as the real cost does.
TEST(Corridors, OptimalCostIsInvariantUnderRotation) {
  auto rotated_problem = [](double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    auto rotate = [&](double x, double y) { return std::array<double, 2>{c * x - s * y, s * x + c * y}; };
    std::vector<Keyframe> keyframes;
    const double xs[] = {0.0, 10.0, 20.0}, ys[] = {0.0, 0.5, 0.0};
    for (int i = 0; i < 3; ++i) {
      const auto p = rotate(xs[i], ys[i]);
      keyframes.push_back(point(2.0 * i, p[0], p[1], 1.0));
    }
    Problem problem = vehicle_problem(keyframes);
    for (int w = 0; w < 2; ++w) {
      PolytopeCorridor slab;  // below the chords y = 0.05 x and y = 1 − 0.05 x, above y = −0.05
      slab.segment = w;
      slab.samples = 8;
      // At the samples: each continuous refinement is rotation invariant too, but the roof
      // the two chords make at the middle keyframe forces a stop there that refinement only
      // approaches, so refined costs differ by where it stopped.
      slab.guarantee = Guarantee::kSamples;
      const auto n = rotate(w == 0 ? -0.05 : 0.05, 1.0);
      slab.normals.push_back({n[0], n[1], 0.0});
      slab.offsets.push_back(w == 0 ? 0.0 : 1.0);
      const auto lower = rotate(0.0, -1.0);
      slab.normals.push_back({lower[0], lower[1], 0.0});
      slab.offsets.push_back(0.05);
      problem.vehicles[0].polytopes.push_back(slab);
    }
    return problem;
  };
  const Plan reference = plan_keyframes(rotated_problem(0.0));
  ASSERT_TRUE(reference.ok()) << reference.report();
  ASSERT_GT(reference.statistics.active_constraints, 0);
  for (double angle : {0.3, 1.0, 2.2}) {
    const Plan plan = plan_keyframes(rotated_problem(angle));
    ASSERT_TRUE(plan.ok()) << plan.report();
    EXPECT_NEAR(plan.cost, reference.cost, 1e-8 * reference.cost) << "angle " << angle;
  }
}

// A long problem (45 segments, 1350 variables, past the dense method's reach): the automatic
// choice is our sparse active set, and it agrees with Ipopt forced onto the same problem
// (1e-6: Ipopt's own tolerance, through the refinement rounds).
TEST(Corridors, LongProblemsAgreeWithIpopt) {
  std::vector<Keyframe> keyframes;
  for (int i = 0; i <= 45; ++i)
    keyframes.push_back(point(1.0 * i, 1.0 * i, std::sin(0.7 * i), 1 + 0.2 * std::cos(1.3 * i)));
  Problem problem = vehicle_problem(keyframes);
  for (int w = 0; w < 45; w += 3) problem.vehicles[0].corridors.push_back({w, 0.05, 6});
  const Plan automatic = plan_keyframes(problem);
  const Plan ipopt = plan_keyframes(problem, {.backend = QpBackend::kIpopt});
  ASSERT_TRUE(automatic.ok()) << automatic.report();
  ASSERT_TRUE(ipopt.ok()) << ipopt.report();
  EXPECT_EQ(automatic.statistics.qp_solver, QpSolverKind::kActiveSet);
  EXPECT_EQ(ipopt.statistics.qp_solver, QpSolverKind::kIpopt);
  EXPECT_GT(automatic.statistics.active_constraints, 0);
  EXPECT_NEAR(automatic.cost, ipopt.cost, 1e-6 * ipopt.cost);
}

// Constraints that never bind change nothing: same plan as the direct solve (1e-9).
TEST(Corridors, InactiveConstraintsGiveTheDirectSolution) {
  Problem problem = figure_6_1();
  problem.vehicles[0].corridors[0].half_width = 10.0;
  Problem free_problem = problem;
  free_problem.vehicles[0].corridors.clear();
  const Plan plan = plan_keyframes(problem), free_plan = plan_keyframes(free_problem);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan.statistics.active_constraints, 0);
  EXPECT_NEAR(plan.cost, free_plan.cost, 1e-9 * free_plan.cost);
  ASSERT_TRUE(plan.vehicles[0].constraint_violation.corridor);
  EXPECT_EQ(*plan.vehicles[0].constraint_violation.corridor, 0.0);
}

// A velocity bound below a velocity a keyframe fixes cannot hold: status infeasible, and the
// message names the bound — never a plan that violates it.
// Three hoops with a box polytope on its first segment (4 faces), `samples` per family and
// `guarantee` on every corridor and the polytope.
Problem hoops_with_polytope(Guarantee guarantee, int samples) {
  Problem problem = three_hoops();
  Vehicle& vehicle = problem.vehicles[0];
  vehicle.polytopes.push_back(
      {0, {{{0, 0, 1}}, {{0, 0, -1}}, {{0, 1, 0}}, {{0, -1, 0}}}, {1.3, -0.7, 0.3, 0.3}});
  for (Corridor& corridor : vehicle.corridors) corridor.guarantee = guarantee, corridor.samples = samples;
  for (PolytopeCorridor& polytope : vehicle.polytopes)
    polytope.guarantee = guarantee, polytope.samples = samples;
  return problem;
}

// The rows the work limit counts before anything is built equal the rows the QP is built
// with (motion limits, taken in lazily, apart): three hoops' corridors and a polytope,
// continuous and sampled, with a velocity bound, at n_p = 8 and 10.
TEST(WorkLimit, CountedRowsAreTheBuiltRows) {
  for (const int coefficients : {8, 10})
    for (const Guarantee guarantee : {Guarantee::kContinuous, Guarantee::kSamples}) {
      Problem problem = hoops_with_polytope(guarantee, 7);
      problem.basis.coefficients = coefficients;
      Vehicle& vehicle = problem.vehicles[0];
      DerivativeBound bound;
      bound.max[0] = 5.0;
      bound.min[1] = -4.0;
      bound.segments = {1, 2};
      bound.guarantee = guarantee;
      bound.samples = 5;
      vehicle.bounds.push_back(bound);
      ASSERT_TRUE(validate(problem).empty());
      const RowCount count = initial_inequality_rows(vehicle, 0, coefficients);
      const JointPositionQp qp(vehicle, 0, problem.basis, NondimensionalFrame(vehicle.keyframes));
      EXPECT_EQ(count.rows, static_cast<long>(qp.qp().inequality_values.size()))
          << coefficients << " coefficients, " << to_string(guarantee);
      EXPECT_GT(count.largest_rows, 0);
      EXPECT_EQ(count.largest.rfind("vehicles[0].", 0), 0u) << count.largest;
    }
}

// Over the limit, the planner refuses before building anything and names the field that
// gives the most rows; with the limit raised, the same problem plans.
TEST(WorkLimit, AProblemOverTheRowLimitIsInvalidNamingItsLargestSource) {
  Problem problem = hoops_with_polytope(Guarantee::kContinuous, 8);
  problem.vehicles[0].polytopes[0].guarantee = Guarantee::kSamples;
  problem.vehicles[0].polytopes[0].samples = 1000;  // 4 faces: 4000 rows, the most of any field
  const long rows = initial_inequality_rows(problem.vehicles[0], 0, problem.basis.coefficients).rows;
  PlanOptions options;
  options.max_inequality_rows = rows - 1;
  const Plan refused = KeyframePlanner(options).plan(problem);
  ASSERT_EQ(refused.status, PlanStatus::kInvalid) << refused.report();
  ASSERT_EQ(refused.errors.size(), 1u);
  EXPECT_EQ(refused.errors[0].path, "vehicles[0].polytopes[0]");
  EXPECT_NE(refused.errors[0].reason.find(std::to_string(rows) + " inequality rows"), std::string::npos)
      << refused.errors[0].reason;
  options.max_inequality_rows = rows;
  const Plan planned = KeyframePlanner(options).plan(problem);
  EXPECT_TRUE(planned.ok()) << planned.report();
}

TEST(Corridors, InfeasibleProblemNamesTheConstraint) {
  Problem problem = figure_6_1();
  problem.vehicles[0].corridors.clear();
  problem.vehicles[0].keyframes[1].fixed[0][1] = 1.0;
  DerivativeBound bound;
  bound.max[0] = 0.5;
  // At samples the QP proves it infeasible; continuous, validation names the keyframe first
  // (test_validation.cpp, ContinuousConstraintsExcludingTheirOwnKeyframes).
  bound.guarantee = Guarantee::kSamples;
  problem.vehicles[0].bounds.push_back(bound);
  const Plan plan = plan_keyframes(problem);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible) << plan.report();
  EXPECT_TRUE(plan.vehicles.empty());
  EXPECT_NE(plan.message.find("vehicles[0].bounds[0]"), std::string::npos) << plan.message;
}

struct BadCase {
  const char* name;
  std::string vehicle_fields;
  std::string path;
};

class BadInequality : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInequality, IsRejectedWithItsPath) {
  const std::string text = R"({"format": "snapplan.problem/1", "vehicles": [{"id": "a", "keyframes": [
      {"t": 0, "position": [0,0,1]}, {"t": 1, "position": [1,0,1]}, {"t": 2, "position": [2,1,1]}], )" +
                           GetParam().vehicle_fields + "}]}";
  const ProblemReadResult read = read_problem_text(text);
  EXPECT_FALSE(read.problem);
  bool found = false;
  std::string all;
  for (const auto& error : read.errors) {
    found = found || error.path == GetParam().path;
    all += to_string(error) + "\n";
  }
  EXPECT_TRUE(found) << "wanted " << GetParam().path << ", got:\n" << all;
}

INSTANTIATE_TEST_SUITE_P(
    Classes, BadInequality,
    ::testing::Values(
        BadCase{"zero_width", R"("corridors": [{"segment": 0, "half_width": 0}])",
                "vehicles[0].corridors[0].half_width"},
        BadCase{"negative_width", R"("corridors": [{"segment": 0, "half_width": -1}])",
                "vehicles[0].corridors[0].half_width"},
        BadCase{"unknown_segment", R"("corridors": [{"segment": 2, "half_width": 0.1}])",
                "vehicles[0].corridors[0].segment"},
        BadCase{"no_samples", R"("corridors": [{"segment": 0, "half_width": 0.1, "samples": 0}])",
                "vehicles[0].corridors[0].samples"},
        BadCase{"min_above_max",
                R"("bounds": [{"derivative": "velocity", "min": [2, null, null], "max": [1, null, null]}])",
                "vehicles[0].bounds[0].min[0]"},
        BadCase{"unknown_derivative", R"("bounds": [{"derivative": "snap", "max": [1, 1, 1]}])",
                "vehicles[0].bounds[0].derivative"},
        BadCase{"no_limit", R"("bounds": [{"derivative": "velocity"}])", "vehicles[0].bounds[0]"},
        BadCase{"bound_segment", R"("bounds": [{"derivative": "jerk", "max": [1, 1, 1], "segments": [5]}])",
                "vehicles[0].bounds[0].segments[0]"},
        BadCase{"empty_polytope", R"("polytopes": [{"segment": 0, "A": [], "b": []}])",
                "vehicles[0].polytopes[0].A"},
        BadCase{"zero_normal", R"("polytopes": [{"segment": 0, "A": [[0, 0, 0]], "b": [1]}])",
                "vehicles[0].polytopes[0].A[0]"},
        BadCase{"mismatched_b", R"("polytopes": [{"segment": 0, "A": [[1, 0, 0]], "b": [1, 2]}])",
                "vehicles[0].polytopes[0].b"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace snapplan::planner
