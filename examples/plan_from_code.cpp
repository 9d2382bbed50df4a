// Using snapplan as a library: build a problem in code (the one of
// examples/three_keyframes.json), plan it, evaluate and sample the plan, re-plan. Built and
// run by the tests (examples/ is part of the suite), and by the installed-package test as a
// consumer of find_package(snapplan), so this stays true.
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/problem_builder.h"

#include <iostream>

int main() {
  namespace sp = snapplan::planner;
  // Ten Legendre coefficients per segment, minimum snap (the defaults); the first and last
  // keyframes rest with yaw 0 unless told otherwise, as in a problem file.
  sp::ProblemBuilder builder(sp::Basis{.coefficients = 10, .minimize_derivative = 4});
  builder.vehicle("quad", "hummingbird")
      .keyframe(0.0, {0, 0, 1})
      .keyframe(1.5, {1, 2, 1})
      .velocity({sp::kFree, 0.0, sp::kFree})
      .keyframe(3.0, {2, 0, 1})
      .yaw(1.0);
  sp::Problem problem;
  try {
    problem = builder.build();  // validated as a file is: every error with its path
  } catch (const sp::InvalidProblem& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  // Re-planning in a loop? Keep one KeyframePlanner: it reuses the solvers' analyses and
  // buffers, and maps problems that reduce to an earlier nondimensional one (§6.2.2).
  sp::KeyframePlanner planner;
  const sp::Plan plan = planner.plan(problem);
  if (!plan.ok()) {
    std::cerr << plan.report();
    return 3;
  }
  const sp::VehiclePlan& quad = plan.vehicles.front();
  const double middle = 0.5 * (quad.start_time() + quad.end_time());
  std::cout << quad.id << " at t = " << middle << " s: z = " << quad.position(middle).z()
            << " m, vz = " << quad.velocity(middle).z() << " m/s; cost " << plan.cost << "\n";
  // Sampling into Eigen arrays: one row per time.
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(31, quad.start_time(), quad.end_time());
  const Eigen::MatrixX3d speeds = quad.sample(times, 1);
  std::cout << "peak speed on a 0.1 s grid: " << speeds.rowwise().norm().maxCoeff() << " m/s\n";
  return 0;
}
