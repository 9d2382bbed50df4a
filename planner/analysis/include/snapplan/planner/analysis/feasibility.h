#pragma once
// "Can this vehicle fly it?" — the peaks of a plan's kinematic and dynamic quantities,
// each with the time and segment where it occurs, compared with the vehicle's limits
// (vehicle_model.h) and given a three-valued verdict: feasible, infeasible (by how much,
// where), or undetermined.
//
// How the peaks are found, and the error bound each one carries (`bound`, with `certified`).
// Both kinds cost work per segment, never per second of flight: a segment is one polynomial
// of degree < n_p in its normalised time τ whatever its duration (time scaling changes
// magnitudes, not shapes), so a plan that lasts an hour costs what it costs in a second.
//  * Polynomial quantities — speed ‖ṙ‖, acceleration ‖r̈‖, jerk, snap, and thrust
//    u₁ = m‖r̈ + g z_W‖ (maximum and minimum) — are squared norms of polynomials: per segment
//    they are put in Bernstein form (bernstein.h), whose largest coefficient bounds the
//    segment. Segments are then searched by subdivision in order of those bounds, each only
//    while it can beat the best value found so far (the segments' ends and the flatness
//    grid's times below, where the same norms are attained), so the few that can hold the
//    peak are refined. The peak is attained and the true peak lies within [value, bound] with
//    bound − value ≤ 1e-9 of the peak (relative) or 1e-12 absolute: CERTIFIED.
//  * Quantities of the flatness map (flatness.h) — tilt, |ω_xy| = |(p, q)|, |r|, the moments
//    u₂..u₄, each rotor's speed and command (maximum and minimum) — are evaluated on a grid
//    of `grid_intervals` per segment (16). On an interval [a, b], g ≤ max(g(a), g(b)) +
//    M₂ (b − a)²/8 for any g with |g''| ≤ M₂; M₂ is ESTIMATED per segment as 4× the largest
//    second difference on its grid over h². Subdivision happens only where the verdict is at
//    stake — the bound past the limit and the value within it: there the intervals whose
//    bound exceeds the best value are bisected, best first, every quantity of a segment
//    sharing the evaluations, until bound − value ≤ 1e-7 of the value or the verdict is
//    decided (4000 evaluations at most per quantity). Elsewhere a peak is reported as the
//    grid gives it: the largest value on the grid (attained) and the grid's bound, a bracket
//    of a few per cent — the report's cost is the grid's, 17 evaluations per segment, unless
//    a limit is close. With `sampled_tolerance` set, every peak is also refined until
//    bound − value ≤ that fraction of its value, and to 1e-7 wherever the value is within
//    twice that fraction of its limit. The grids
//    are reduced per segment as they are made (its bound per quantity), and the few segments
//    that need refining get theirs again: memory follows the segments (about 0.8 kB each),
//    not the samples. The bounds are estimates (a quantity oscillating faster than the grid
//    resolves can escape them): certified = false.
//
// Verdict of one limit: infeasible when the attained value passes it (a real point of the
// plan violates it, whatever the bound); feasible when the bound is within it; undetermined
// in between. A report's verdict is the worst of its limits (infeasible > undetermined).
// Rotor speeds are reported signed: −√|ω²| where the map demands negative thrust from a
// rotor, which no rotor gives.
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/vehicle_model.h"

#include <optional>
#include <string>

namespace snapplan::planner {

struct FeasibilityOptions {
  int grid_intervals = 16;           // per segment, whatever its duration (at least 2)
  double relative_tolerance = 1e-9;  // certified peaks: bound − value ≤ this × |value|
  // Sampled peaks are refined to 1e-7 where their verdict is at stake (the bound past the
  // limit, the value within); with this set, every one also until bound − value ≤ this ×
  // |value|, and to 1e-7 where the value is within twice this of its limit.
  std::optional<double> sampled_tolerance;
  // Plans of kParallelSegments segments or more walk their first pass (every segment's grid
  // and hulls) on two threads, one per half: the same report to the bit (analyze_feasibility
  // says how). false: one thread, e.g. inside a caller that already uses every core.
  bool parallel = true;

  // Both tolerances in (0, 1) (a non-positive one would refine until the evaluation limit,
  // NaN would silently refine nothing); analyze_feasibility throws std::invalid_argument
  // naming the field otherwise.
  bool valid(std::string* why) const;
};

inline constexpr int kParallelSegments = 2048;
FeasibilityReport analyze_feasibility(const VehiclePlan& plan, const VehicleModel& model,
                                      const FeasibilityOptions& options = {});

// The smallest α in [1/64, 64] such that the plan time-scaled by α (scaling.h, exact) has a
// feasible report and so does every slower scaling tried above it — feasibility is not
// monotone in α (the thrust minimum and rotor minimum speeds can be violated by slowing
// down a plan that falls, and met again by slowing it further), so α is found by scanning
// a geometric grid down from 64 (ratio 2^(1/4)) to the first α that fails, then bisecting
// that bracket to a relative width of 1e-8. α < 1 means the plan could fly faster.
// nullopt when even α = 64 is not feasible (e.g. the vehicle cannot hover within its limits).
std::optional<double> minimum_time_scale(const VehiclePlan& plan, const VehicleModel& model,
                                         const FeasibilityOptions& options = {});

// `snapplan plan --fit-limits`: records α* = minimum_time_scale() in the plan's report and,
// when α* > 1, slows the plan by it (the report is then recomputed: applied_time_scale = α*).
// A plan that is already feasible is never sped up (α* < 1 is only reported): its times
// are the user's. The safety report is kept: slowing lowers every per-axis peak.
void fit_to_limits(VehiclePlan& plan, const VehicleModel& model, const FeasibilityOptions& options = {});
// A team slowed together (thesis §7.3): every vehicle by the largest α* > 1 of the team, about
// the earliest start, so that the vehicles' relative positions recur at the scaled times and
// every pair stays as separated as it was. Each report keeps its own minimum_time_scale.
void fit_team_to_limits(std::vector<VehiclePlan>& plans, const std::vector<VehicleModel>& models,
                        const FeasibilityOptions& options = {});

// The §6.3.3 check of a plan against per-axis thresholds (SafetyCheck in plan.h).
SafetyCheck check_safety(const VehiclePlan& plan, const SafetyThresholds& thresholds);

// The vehicle with its last keyframe's velocity free on x, y and z (the §6.3.3 fallback).
Vehicle with_final_velocity_free(const Vehicle& vehicle);

// Per-axis peaks max |dᵈx_a/dtᵈ| (certified, as above) for the §6.3.3 safety check.
double certified_axis_peak(const VehiclePlan& plan, Axis axis, int derivative,
                           double relative_tolerance = 1e-9, double* time = nullptr);

}  // namespace snapplan::planner
