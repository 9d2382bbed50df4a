#pragma once
// Optimal keyframe navigation (thesis §6.2.1): validate, nondimensionalise, build one
// MinSnapProblem per axis, solve (directly, or as one QP with the vehicle's corridors,
// polytopes and derivative bounds), map back exactly, and check the inequalities densely.
//
#include "snapplan/planner/plan.h"
#include "snapplan/planner/problem.h"
#include "snapplan/solvers/branch_and_bound.h"
#include "snapplan/solvers/equality_qp.h"

#include <Eigen/Dense>

#include <functional>
#include <ostream>
#include <utility>
#include <vector>

namespace snapplan::planner {

// Which solver takes the problems with inequalities (equality-only ones are always solved
// directly through their sparse KKT system). kAuto: our dense dual active-set QP up to
// kDenseVariableLimit variables (x, y, z together: 40 segments of 10 coefficients), Ipopt's
// sparse interior point beyond.
enum class QpBackend { kAuto, kActiveSet, kIpopt };
inline constexpr int kDenseVariableLimit = 1200;

// A trajectory the obstacle search found, better than the ones before it: it keeps out of
// every obstacle at every time step (the final FCL clearance check has not run on it).
struct IncumbentPlan {
  size_t vehicle = 0;        // index in the problem
  int number = 0;            // 1, 2, … per vehicle
  VehiclePlan plan;          // trajectories and costs, no reports
  double bound = 0.0;        // a lower bound on the vehicle's optimal cost at that moment
};

struct PlanOptions {
  QpBackend backend = QpBackend::kAuto;
  // Times per segment at which the inequalities are re-checked after the solve.
  int check_points_per_segment = 400;
  // Keep nondimensional solutions (equality-only axes) and map them to later problems that
  // reduce to the same nondimensional problem instead of solving again — the thesis's
  // spatial scaling (§6.2.2): e.g. every rest-to-rest move of one duration pattern, any
  // start, goal and time scale. A KeyframePlanner keeps the last 64.
  bool reuse_solutions = true;
  // Attach a feasibility report (feasibility.h) to every vehicle's plan.
  bool feasibility = true;
  // Slow each vehicle's plan to its minimal feasible time scale when it is above 1
  // (fit_to_limits in feasibility.h); implies `feasibility`.
  bool fit_limits = false;
  // The obstacle search (obstacle_avoidance): branching rule, node QPs warm-started from
  // their parent, and lazily added (obstacle, step) pairs — defaults are the fastest
  // measured; the others exist to measure them (bench_obstacles).
  solvers::BranchingRule branching = solvers::BranchingRule::kMostViolated;
  bool warm_start_nodes = true;
  bool lazy_obstacle_pairs = true;
  // The branch and bound's progress lines (nodes, open nodes, incumbent, bound, gap, time)
  // every `search_log_interval_s` and at each incumbent; nullptr: none.
  std::ostream* search_log = nullptr;
  double search_log_interval_s = 1.0;
  // Polled before each vehicle, by the obstacle search between nodes and after it: true
  // abandons planning at once — kSolverFailed, message "interrupted", no vehicles (the
  // checks after the search are skipped, and an unchecked trajectory is no plan): a
  // cancelled request or a server shutting down.
  std::function<bool()> interrupted = nullptr;
  // Each better trajectory the obstacle search finds for the vehicle being planned (the last
  // one is the plan's, when the search closes): what the service streams as intermediate
  // replies (is_final = false).
  std::function<void(const IncumbentPlan&)> on_incumbent = nullptr;
};

// Plans problems one after another, keeping the solvers' symbolic analyses and buffers:
// re-planning a problem of the same structure (same segment count and fixed pattern) pays
// only the numeric work. Not thread-safe: use one planner per thread.
class KeyframePlanner {
 public:
  explicit KeyframePlanner(PlanOptions options = {});
  // Plans every vehicle. Never throws on bad input: an invalid problem gives kInvalid with
  // every error, a failed solve kSolverFailed with the reason.
  Plan plan(const Problem& problem);
  // New options for the next plans (e.g. a request's callbacks); the caches stay.
  void set_options(PlanOptions options) { options_ = std::move(options); }

  // A nondimensional problem of one axis is fixed by the basis, the durations T̃, the fixed
  // pattern and the fixed values; its solution serves every problem that maps to it.
  struct CachedSolution {
    int coefficients = 0, minimized_derivative = 0;
    std::vector<double> durations;
    std::vector<unsigned> pattern;
    std::vector<FixedValues> values;
    Eigen::VectorXd solution;

    bool matches(const CachedSolution& other) const {
      return coefficients == other.coefficients && minimized_derivative == other.minimized_derivative &&
             durations == other.durations && pattern == other.pattern && values == other.values;
    }
  };

 private:
  // One vehicle at its keyframes (after segment-time optimisation when asked); its
  // statistics and any failure message go to `plan`.
  PlanStatus plan_vehicle(const Problem& problem, size_t index, const Vehicle& vehicle, VehiclePlan& vehicle_plan,
                          Plan& plan);

  PlanOptions options_;
  std::vector<CachedSolution> cache_;
  solvers::EqualityQpSolver position_solver_;
  solvers::EqualityQpSolver yaw_solver_;
};

// KeyframePlanner(options).plan(problem): a one-off plan.
Plan plan_keyframes(const Problem& problem, const PlanOptions& options = {});

}  // namespace snapplan::planner
