// Plans (model/plan.h): which statuses are a usable plan, statistics of several solves added
// up, the names of the QP solver kinds, and a vehicle plan's exact time scaling (costs by
// α^{1−2k}, §6.2.1; the reports that do not scale dropped).
#include "snapplan/planner/model/plan.h"

#include "test_problems.h"

#include <gtest/gtest.h>

#include <cmath>

namespace snapplan::planner {
namespace {

TEST(Plan, OkNeedsAStatusWithATrajectoryAndTheTrajectories) {
  Plan plan = test_problems::two_vehicle_plan();
  ASSERT_EQ(plan.status, PlanStatus::kOptimal);
  EXPECT_TRUE(plan.ok());
  for (PlanStatus status : {PlanStatus::kFeasible, PlanStatus::kTimeout}) {
    plan.status = status;
    EXPECT_TRUE(plan.ok()) << to_string(status);
  }
  for (PlanStatus status : {PlanStatus::kNotRun, PlanStatus::kInvalid, PlanStatus::kSolverFailed,
                            PlanStatus::kInfeasible, PlanStatus::kUnsafe, PlanStatus::kCollision}) {
    plan.status = status;
    EXPECT_FALSE(plan.ok()) << to_string(status);
  }
  plan.status = PlanStatus::kTimeout;  // the deadline passed before any plan was found
  plan.vehicles.clear();
  EXPECT_FALSE(plan.ok());
}

TEST(SolveStatistics, AddSumsCountsAndKeepsTheWorst) {
  SolveStatistics total{.variables = 10,
                        .constraints = 4,
                        .factorizations = 1,
                        .refinement_steps = 2,
                        .kkt_residual = 1e-12,
                        .inequalities = 0,
                        .active_constraints = 0,
                        .qp_iterations = 0,
                        .reused_solutions = 1,
                        .qp_solver = QpSolverKind::kNone};
  total.add({.variables = 30,
             .constraints = 6,
             .factorizations = 0,
             .refinement_steps = 1,
             .kkt_residual = 1e-9,
             .inequalities = 5,
             .active_constraints = 2,
             .qp_iterations = 7,
             .reused_solutions = 0,
             .qp_solver = QpSolverKind::kActiveSet});
  EXPECT_EQ(total.variables, 40);
  EXPECT_EQ(total.constraints, 10);
  EXPECT_EQ(total.factorizations, 1);
  EXPECT_EQ(total.refinement_steps, 2);
  EXPECT_EQ(total.kkt_residual, 1e-9);
  EXPECT_EQ(total.inequalities, 5);
  EXPECT_EQ(total.active_constraints, 2);
  EXPECT_EQ(total.qp_iterations, 7);
  EXPECT_EQ(total.reused_solutions, 1);
  EXPECT_EQ(total.qp_solver, QpSolverKind::kActiveSet);
  total.add({});  // a solve without inequalities keeps the solver's name
  EXPECT_EQ(total.qp_solver, QpSolverKind::kActiveSet);
  EXPECT_EQ(to_string(QpSolverKind::kNone), "none");
  EXPECT_EQ(to_string(QpSolverKind::kIpopt), "ipopt");
  EXPECT_EQ(to_string(QpSolverKind::kBranchAndBound), "branch_and_bound");
}

// Position cost (k = 4) by α⁻⁷, yaw cost (k = 2) by α⁻³; the feasibility report dropped.
TEST(VehiclePlanScaling, CostsScaleExactlyAndReportsAreDropped) {
  const Plan plan = test_problems::two_vehicle_plan();
  const VehiclePlan& vehicle = plan.vehicles[0];
  ASSERT_TRUE(vehicle.feasibility);
  const double alpha = 1.7;
  const VehiclePlan scaled = time_scaled(vehicle, alpha);
  EXPECT_NEAR(scaled.cost, std::pow(alpha, -7) * vehicle.cost, 1e-12 * vehicle.cost);
  EXPECT_NEAR(scaled.yaw_cost, std::pow(alpha, -3) * vehicle.yaw_cost, 1e-12 * (1.0 + vehicle.yaw_cost));
  EXPECT_EQ(scaled.start_time(), vehicle.start_time());
  EXPECT_NEAR(scaled.end_time(), vehicle.start_time() + alpha * (vehicle.end_time() - vehicle.start_time()),
              1e-12);
  EXPECT_FALSE(scaled.feasibility);
  EXPECT_FALSE(scaled.clearance);
  EXPECT_THROW(time_scaled(vehicle, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::planner
