#pragma once
// Which solver takes a position QP with inequalities. Equality-only problems are always
// solved directly through their sparse KKT system (solvers/equality_qp.h); this choice is
// the formulation's, shared by the keyframe planner, segment times and the obstacle search.

namespace snapplan::planner {

// kAuto: our dense dual active-set QP up to kDenseVariableLimit variables (x, y, z
// together: 40 segments of 10 coefficients), Ipopt's sparse interior point beyond.
enum class QpBackend { kAuto, kActiveSet, kIpopt };
inline constexpr int kDenseVariableLimit = 1200;

}  // namespace snapplan::planner
