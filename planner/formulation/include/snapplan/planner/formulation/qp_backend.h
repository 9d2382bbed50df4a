#pragma once
// Which solver takes a position QP with inequalities. Equality-only problems are always
// solved directly through their sparse KKT system (solvers/equality_qp.h); this choice is
// the formulation's, shared by the keyframe planner, segment times and the obstacle search.

namespace snapplan::planner {

// kAuto and kActiveSet: our sparse dual active-set QP (solvers/sparse_dual_active_set_qp.h)
// at every size: on random corridors (docs/benchmarks.md, bench_qp) one QP is 29–76× faster
// than Ipopt's interior point from 5 to 100 segments and whole plans 15× at 500, and it is
// exact where Ipopt stops at its tolerance.
// kIpopt: Ipopt, forced (a second solver, for comparison).
enum class QpBackend { kAuto, kActiveSet, kIpopt };
// The branch and bound's node QPs are dense (solvers/dual_active_set_qp.h, O(n³) set-up):
// obstacle and pair searches take at most this many variables (x, y, z of every vehicle).
inline constexpr int kDenseVariableLimit = 1200;

}  // namespace snapplan::planner
