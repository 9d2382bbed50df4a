#pragma once
// A vehicle's MotionLimits (problem.h) as linear families (P) of inequality_constraints.h.
//
// Norms. ‖v‖ ≤ r is replaced by d·v ≤ ρ r for the unit directions d of sphere_directions(): the
// 162 vertices of an icosahedron whose faces are split in four twice, projected onto the unit
// sphere. Any unit vector lies within the covering angle θ of one of them, so d·v ≥ ‖v‖ cos θ for
// that d, and with ρ = cos θ the polyhedron lies inside the ball: a plan that keeps the rows
// keeps the limit. ρ is computed exactly, not assumed: the polyhedron {d·v ≤ 1} has one vertex
// per face of the directions' hull (the subdivided triangles, checked to be hull faces), and
// ρ = 1 / (its farthest vertex) = 0.98225. The polyhedron contains the ball of radius ρ r, so at
// most 1.8 % of a limit is given up (none along the directions themselves).
//
// Thrust (§2.3: u = r̈ + g z_W = (f/m) z_B). ‖u‖ ≤ f_max/m through the same directions,
// d·r̈ ≤ ρ f_max/m − g d_z; u_z ≥ f_min/m, the convex inner part of ‖u‖ ≥ f_min/m (‖u‖ ≥ u_z).
// Tilt: u in the cone of half-angle θ_max about z_W, ‖u_xy‖ ≤ tan θ_max u_z, replaced by
// h_j·u_xy ≤ cos(π/J) tan θ_max u_z for J = kConeSides horizontal unit vectors h_j spaced 2π/J
// apart (every horizontal direction is within π/J of one): at most 1 − cos(π/24) = 0.86 % of
// tan θ_max is given up.
#include "snapplan/planner/formulation/constraint_family.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"

#include <Eigen/Dense>

#include <optional>
#include <vector>

namespace snapplan::planner {

const std::vector<Eigen::Vector3d>& sphere_directions();
double sphere_inner_ratio();  // ρ above
inline constexpr int kConeSides = kTiltLimitPlanes;

// The families of vehicle `index`'s limits (none when it has none), one per direction and
// segment, kind ConstraintKind::kMotionLimit, source "vehicles[i].limits.<name>".
std::vector<PointConstraint> motion_limit_constraints(const Vehicle& vehicle, size_t index);

// The largest excess of the plan over its vehicle's limits at `points_per_segment` equally
// spaced times per segment (ends included), each as a fraction of its limit (‖ṙ‖/speed − 1,
// …, tan(tilt)/tan(θ_max) − 1), measured on the true norms and cone, not on the polyhedra:
// max(0, that), or nullopt without limits.
std::optional<double> motion_limit_excess(const Vehicle& vehicle, const VehiclePlan& plan,
                                          int points_per_segment);

}  // namespace snapplan::planner
