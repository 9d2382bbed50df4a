#pragma once
// Intercept requests (problem.h, Intercept; thesis §6.3.2 flying through a thrown hoop, §6.3.3
// catching a ball): the planner chooses the time T in the window and plans from the vehicle's
// start keyframe to the target's predicted state at T (target.h).
//
// Choice. J(T) is the vehicle's optimal position cost with the intercept keyframe at T — the
// planner's own QP (SegmentCostFunction: limits and inequalities included; a time at which it
// is infeasible counts as +∞) — and T minimises J(T) + k_T T (Intercept::time_penalty). The
// objective is evaluated at `samples` equally spaced times, the window's
// ends included, then golden-section search refines the bracket of the best sample to 1e-6 of
// the window: exact if J is unimodal on that bracket, and no minimum narrower than the grid's
// spacing elsewhere is missed. From a rest start with the velocity free at the intercept and
// no inequalities, every evaluation is the fixed-terminal-time problem of §6.2.2 for one
// nondimensional solution: J(T) comes from its spatial scaling (three unit solves in all)
// instead of a QP per time.
#include "snapplan/planner/formulation/joint_position_qp.h"
#include "snapplan/planner/formulation/qp_backend.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"
#include "snapplan/planner/model/target.h"

#include <string>

namespace snapplan::planner {

// The intercept keyframe and the vehicle with it: target.h.

struct InterceptChoice {
  PlanStatus status = PlanStatus::kNotRun;  // kOptimal, or kInfeasible at every time tried
  std::string message;
  double time = 0.0, cost = 0.0;  // T and J(T), without the penalty
  int evaluations = 0;            // QP solves: of J(T), or the three unit problems of the fast path
  bool ok() const { return status == PlanStatus::kOptimal; }
};
InterceptChoice choose_intercept(const Vehicle& vehicle, size_t index, const Basis& basis,
                                 QpBackend backend = QpBackend::kAuto, RefinementOptions refinement = {});

}  // namespace snapplan::planner
