// Using snapplan as a library: read a problem file, plan, evaluate, re-plan. Built and run
// by the tests (examples/ is part of the suite), so this stays true.
//   usage: plan_from_code PROBLEM.json
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <iostream>

int main(int argc, char** argv) {
  namespace sp = snapplan::planner;
  if (argc != 2) {
    std::cerr << "usage: plan_from_code PROBLEM.json\n";
    return 2;
  }
  const sp::ProblemReadResult read = sp::read_problem_file(argv[1]);
  if (!read.problem) {
    for (const sp::ValidationError& error : read.errors) std::cerr << sp::to_string(error) << "\n";
    return 2;
  }
  // Re-planning in a loop? Keep one KeyframePlanner: it reuses the solvers' analyses and
  // buffers, and maps problems that reduce to an earlier nondimensional one (§6.2.2).
  sp::KeyframePlanner planner;
  const sp::Plan plan = planner.plan(*read.problem);
  if (!plan.ok()) {
    std::cerr << plan.report();
    return 3;
  }
  const sp::VehiclePlan& vehicle = plan.vehicles.front();
  const double middle = 0.5 * (vehicle.start_time() + vehicle.end_time());
  std::cout << vehicle.id << " at t = " << middle << " s: z = " << vehicle.axis(sp::Axis::kZ).evaluate(middle)
            << " m, vz = " << vehicle.axis(sp::Axis::kZ).evaluate(middle, 1) << " m/s; cost " << plan.cost
            << "\n";
  return 0;
}
