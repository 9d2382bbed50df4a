#pragma once
// What one run of one benchmark case measured (measurement.h runs it, record_json.h writes it).
#include <optional>
#include <string>

namespace snapplan::bench {

// One run of one case, as the planner reported it. Counts are deterministic for a given
// build and problem (the comparison uses them); times are not.
struct RunRecord {
  std::string status;  // a plan status name (planner/model/plan.h), or "crashed", "hung"
  std::string message;
  std::optional<double> cost;  // the objective: Σ μ_q J_q for a team, J for one vehicle
  double total_s = 0.0;        // Plan::solve_time_s
  double validation_s = 0.0, build_s = 0.0, solve_s = 0.0, feasibility_s = 0.0, clearance_s = 0.0;
  long qp_iterations = 0;
  std::optional<long> nodes;  // the collision search's, when there was one
  std::optional<double> n_q, n_p, n_k, n_c, n_b;
  std::optional<double> t1_s, t_opt_s, gap;  // T1, the search's whole time (the proof), its gap
  std::optional<std::string> verdict;        // the worst feasibility verdict over the vehicles
  std::optional<double> peak_speed, peak_tilt_deg;
  int segments = 0;      // over all vehicles
  long peak_rss_kb = 0;  // the child process's peak resident memory
};

}  // namespace snapplan::bench
