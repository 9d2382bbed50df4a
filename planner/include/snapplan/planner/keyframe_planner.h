#pragma once
// Optimal keyframe navigation (thesis §6.2.1): validate, nondimensionalise, solve each axis
// (directly — the chain solver or MinSnapProblem's KKT, direct_min_snap.h — or as one QP with
// the vehicle's corridors, polytopes and derivative bounds), map back exactly, and check the
// inequalities densely.
//
#include "snapplan/planner/formulation/direct_min_snap.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"
#include "snapplan/planner/plan_options.h"

#include <Eigen/Dense>

#include <string>
#include <utility>
#include <vector>

namespace snapplan::planner {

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

    size_t bytes() const {
      return durations.size() * sizeof(double) + pattern.size() * sizeof(unsigned) +
             values.size() * sizeof(FixedValues) + static_cast<size_t>(solution.size()) * sizeof(double);
    }
    bool matches(const CachedSolution& other) const {
      return coefficients == other.coefficients && minimized_derivative == other.minimized_derivative &&
             durations == other.durations && pattern == other.pattern && values == other.values;
    }
  };

 private:
  Plan plan_headings(const Problem& problem);  // plan() once its intercepts are chosen
  // The vehicles as planned, one per problem vehicle: the problem's own, or its retimed copy
  // (optimised times, the safety fallback). Copies are made only where something changed: a
  // vehicle of 10⁵ keyframes is 37 MB.
  using PlannedVehicles = std::vector<const Vehicle*>;
  // The times a vehicle is planned at: scaled to its limits (fastest), optimised (time), both;
  // `retimed` is set to the vehicle at those times, and left empty when its own are kept.
  PlanStatus choose_times(const Problem& problem, size_t index, const Vehicle& given,
                          std::optional<Vehicle>& retimed, std::optional<SegmentTimeResult>& segment_times,
                          Plan& plan) const;
  Plan plan_as_given(const Problem& problem);  // plan_headings() after moving yaws and fixing attitudes
  // One vehicle at its keyframes (after segment-time optimisation when asked: `retimed` is
  // then the vehicle at the times it was planned at), with its checks; its statistics and
  // any failure message go to `plan`.
  PlanStatus plan_vehicle(const Problem& problem, size_t index, const Vehicle& vehicle,
                          VehiclePlan& vehicle_plan, std::optional<Vehicle>& retimed, Plan& plan);
  // The checks of a trajectory: inequalities densely, FCL clearance, feasibility (their
  // times added to `phases`).
  void check_vehicle(const Problem& problem, size_t index, const Vehicle& vehicle, VehiclePlan& vehicle_plan,
                     PhaseTimes& phases) const;
  // §7.3 on vehicles planned on their own (plan.vehicles): when some pair breaks its rule,
  // the team as one mixed-integer problem (collision_avoidance.h), its trajectories and
  // checks replacing theirs. Sets plan.team; the search's status.
  PlanStatus plan_team(const Problem& problem, const PlannedVehicles& planned, Plan& plan);

  // §6.3.3 on a planned vehicle: its safety report, the fallback with the final velocity
  // free when it is unsafe (then `retimed` is the fallback's vehicle); true when neither is
  // safe.
  bool apply_safety_check(const Problem& problem, size_t index, const Vehicle& vehicle,
                          VehiclePlan& vehicle_plan, std::optional<Vehicle>& retimed, Plan& plan);
  // PlanOptions::fit_limits on the planned vehicles — each on its own, or a team together
  // (fit_team_to_limits) — with the clearance checked again where they were slowed; the first
  // collision they then have, if any.
  std::string fit_limits(const Problem& problem, const PlannedVehicles& planned, Plan& plan);

  PlanOptions options_;
  std::vector<CachedSolution> cache_;
  DirectMinSnapSolver position_solver_;
  DirectMinSnapSolver yaw_solver_;
};

// KeyframePlanner(options).plan(problem): a one-off plan.
Plan plan_keyframes(const Problem& problem, const PlanOptions& options = {});

}  // namespace snapplan::planner
