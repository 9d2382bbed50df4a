#pragma once
// Keyframe times from a vehicle's limits, for problems that give waypoints without times
// (Vehicle::allocate_times: only the first keyframe has a `t`). Each segment gets the
// shortest time in which a point mass moves the straight distance between its keyframes from
// rest to rest with speed ≤ v and acceleration ≤ a: accelerate, coast, brake. That time is a
// lower bound on what a smooth plan of the segment alone needs, so the planner then scales
// every duration up by the smallest factor at which the plan keeps the limits (the fastest
// search, keyframe_planner.cpp), and segment-time optimisation, when asked, moves time
// between the segments.
#include "snapplan/planner/model/problem.h"

#include <optional>

namespace snapplan::planner {

// d/v + v/a when d ≥ v²/a (the speed limit is reached), else 2 √(d/a).
double rest_to_rest_time(double distance, double speed, double acceleration);

// The acceleration allocation assumes: limits.acceleration, else what the vehicle model can
// give in every direction — min(g tan θ_max, f_max/m − g, g − f_min/m) with f the four rotors'
// thrust range; nullopt for an unknown model.
std::optional<double> allocation_acceleration(const Vehicle& vehicle);

// A segment that does not move (a turn on the spot) gets this fraction of the longest one.
inline constexpr double kStillSegmentFraction = 0.05;

// Sets the times of a vehicle with allocate_times from its first keyframe's: t_{k+1} = t_k +
// rest_to_rest_time(‖p_{k+1} − p_k‖, limits.speed, allocation_acceleration). False, with the
// times left as they are, when something it needs is missing (no speed limit, a position not
// fixed on every axis, no movement at all, an unknown model): validation names it.
bool allocate_times(Vehicle& vehicle);

}  // namespace snapplan::planner
