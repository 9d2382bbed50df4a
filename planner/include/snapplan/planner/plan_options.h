#pragma once
// What a caller of the planner chooses (keyframe_planner.h): the QP backend, the checks,
// the obstacle search's rules, progress lines, interruption and streamed incumbents. Apart
// from the planner so that its steps (the obstacle search) read them without seeing it.
#include "snapplan/planner/formulation/qp_backend.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/solvers/branch_and_bound.h"

#include <cstddef>
#include <functional>
#include <ostream>
#include <vector>

namespace snapplan::planner {

// Trajectories the collision search found, better than the ones before: one vehicle's, or
// a whole team's. They keep out of every obstacle at every time step, and a team's keep every
// pair separated at its enforced times (the final FCL checks have not run on them).
struct IncumbentPlan {
  std::vector<size_t> vehicles;    // indices in the problem
  int number = 0;                  // 1, 2, … per search
  std::vector<VehiclePlan> plans;  // trajectories and costs, no reports
  double cost = 0.0;               // Σ μ_q J_q over those vehicles (7.7)
  // A lower bound on the optimum of the restriction being searched at that moment (its
  // collision steps): a later refinement of the steps (search_collisions) may go below it.
  double bound = 0.0;
};

struct PlanOptions {
  QpBackend backend = QpBackend::kAuto;
  // Times per segment at which the inequalities are re-checked after the solve.
  int check_points_per_segment = 400;
  // Continuous-time inequalities (Guarantee::kContinuous): sub-intervals are split while
  // the control-point hull binds with the constraint more than `continuous_tolerance` (its SI
  // units: m, m/s, …) below its bound there, at most `continuous_rounds` times.
  double continuous_tolerance = 1e-4;
  int continuous_rounds = 8;
  int continuous_max_rows = 20000;  // no refinement past this many inequality rows (RefinementOptions)
  // Obstacles and pairs with collision.guarantee continuous: intervals where the restriction
  // binds the optimum are split and searched again until a round lowers the cost by less
  // than `obstacle_refinement_tolerance` of it, for at most `obstacle_refinement_rounds`
  // rounds (search_collisions, which also bounds the rounds' nodes); 0 rounds: the steps as
  // given (collision.steps_per_segment).
  double obstacle_refinement_tolerance = 1e-3;
  int obstacle_refinement_rounds = 8;
  // A vehicle whose QP would start with more inequality rows than this (its corridors,
  // polytopes and bounds: samples, or control points of one interval per family) is refused as
  // invalid before anything is built (inequality_constraints.h, initial_inequality_rows).
  long max_inequality_rows = 100000;
  // Keep nondimensional solutions (equality-only axes) and map them to later problems that
  // reduce to the same nondimensional problem instead of solving again — the thesis's
  // spatial scaling (§6.2.2): e.g. every rest-to-rest move of one duration pattern, any
  // start, goal and time scale. A KeyframePlanner keeps the last 64, in 32 MB at most.
  bool reuse_solutions = true;
  // Attach a feasibility report (feasibility.h) to every vehicle's plan.
  bool feasibility = true;
  // Slow each vehicle's plan to its minimal feasible time scale when it is above 1
  // (fit_to_limits in feasibility.h; a team together, by its largest: fit_team_to_limits);
  // implies `feasibility`.
  bool fit_limits = false;
  // With fit_limits: slow until within `limit_margin` of every limit (0 < margin ≤ 1;
  // with_margin in vehicle_model.h: 0.9 keeps 10 % of each limit in hand). The reports stay
  // against the vehicle's real limits.
  double limit_margin = 1.0;
  // A vehicle whose feasibility verdict is infeasible or undetermined makes the plan
  // PlanStatus::kUnflyable, its message naming the limit (`snapplan plan --require-feasible`);
  // implies `feasibility`.
  bool require_feasible = false;
  // The collision search (collision_avoidance): branching rule, node QPs warm-started from
  // their parent, and lazily added disjunctions (obstacles and pairs) — defaults are the fastest
  // measured; the others exist to measure them (bench_obstacles).
  solvers::BranchingRule branching = solvers::BranchingRule::kMostViolated;
  bool warm_start_nodes = true;
  bool lazy_obstacle_pairs = true;
  // The branch and bound's progress lines (nodes, open nodes, incumbent, bound, gap, time)
  // every `search_log_interval_s` and at each incumbent; nullptr: none.
  std::ostream* search_log = nullptr;
  double search_log_interval_s = 1.0;
  // Polled before each vehicle, by the obstacle search between nodes and after it, and before
  // each solve of segment-time optimisation, the fastest-times search and continuous
  // refinement (RefinementOptions::interrupted): true
  // abandons planning at once — kSolverFailed, message "interrupted", no vehicles (the
  // checks after the search are skipped, and an unchecked trajectory is no plan): a
  // cancelled request or a server shutting down.
  std::function<bool()> interrupted = nullptr;
  // Each better trajectory the obstacle search finds for the vehicle being planned (the last
  // one is the plan's, when the search closes): what the service streams as intermediate
  // replies (is_final = false).
  std::function<void(const IncumbentPlan&)> on_incumbent = nullptr;
};

}  // namespace snapplan::planner
