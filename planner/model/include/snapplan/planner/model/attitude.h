#pragma once
// Attitude keyframes. Through the flatness map (thesis §2.3, (2.22)) the body's z axis is the
// thrust direction, z_B = t/‖t‖ with t = r̈ + g z_W, and with the Z-X-Y Euler angles of §2.1,
// R = R_z(ψ) R_x(φ) R_y(θ), so z_B = R_z(ψ) (sin θ, −sin φ cos θ, cos φ cos θ). A keyframe that
// fixes roll φ and pitch θ therefore fixes z_B once its yaw ψ is known, and with the thrust
// magnitude c = ‖t‖ — given, or by default the one that keeps the height (t_z = g, so
// c = g / z_B,z) — the acceleration is fixed: r̈ = c z_B − g z_W, three linear equalities, the
// same kind as a fixed acceleration. The form implemented is this one (fixed magnitude);
// fixing only the direction would need the two equalities (I − z_B z_Bᵀ) t = 0 coupling the
// axes, which the per-axis keyframe conditions cannot state.
#include "snapplan/planner/model/problem.h"

#include <Eigen/Dense>

namespace snapplan::planner {

Eigen::Vector3d thrust_direction(double roll, double pitch, double yaw);  // z_B
Eigen::Vector3d attitude_acceleration(const Attitude& attitude, double yaw);

// Every keyframe attitude of a validated problem whose yaws are as planned (yaw.h applied, so
// "hold" is resolved) becomes its fixed acceleration; the attitude is cleared.
void apply_attitudes(Problem& problem);
bool has_attitudes(const Problem& problem);

}  // namespace snapplan::planner
