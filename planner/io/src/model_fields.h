#pragma once
// Internal: the field tables (field_table.h) of the model types that both file formats use,
// and the file names of every model enum. The problem file reads them with
// Presence::kDefaults (every field may be absent), the plan file as described.
#include "field_table.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"

namespace snapplan::planner::field_table {

template <>
struct EnumNames<PlanStatus> {
  static constexpr std::array values = {
      PlanStatus::kNotRun,     PlanStatus::kOptimal,  PlanStatus::kInvalid,  PlanStatus::kSolverFailed,
      PlanStatus::kInfeasible, PlanStatus::kUnsafe,   PlanStatus::kFeasible, PlanStatus::kTimeout,
      PlanStatus::kCollision,  PlanStatus::kUnflyable};
  static constexpr const char* what = "status";
};
template <>
struct EnumNames<Verdict> {
  static constexpr std::array values = {Verdict::kFeasible, Verdict::kInfeasible, Verdict::kUndetermined};
  static constexpr const char* what = "verdict";
};
template <>
struct EnumNames<SegmentTimeMethod> {
  static constexpr std::array values = {SegmentTimeMethod::kFiniteDifference, SegmentTimeMethod::kGradient,
                                        SegmentTimeMethod::kLbfgs, SegmentTimeMethod::kNlopt};
  static constexpr const char* what = "method";
};
template <>
struct EnumNames<QpSolverKind> {
  static constexpr std::array values = {QpSolverKind::kNone, QpSolverKind::kActiveSet, QpSolverKind::kIpopt,
                                        QpSolverKind::kBranchAndBound};
  static constexpr const char* what = "QP solver";
};
template <>
struct EnumNames<solvers::SearchStatus> {
  using S = solvers::SearchStatus;
  static constexpr std::array values = {S::kNotRun,     S::kOptimal,    S::kFeasible,
                                        S::kInfeasible, S::kNoSolution, S::kNumericalFailure};
  static constexpr const char* what = "search status";
};
template <>
struct EnumNames<geometry::VehicleShape> {
  static constexpr std::array values = {geometry::VehicleShape::kBox, geometry::VehicleShape::kCylinder};
  static constexpr const char* what = "shape";
};

template <>
struct EnumNames<Guarantee> {
  static constexpr std::array values = {Guarantee::kContinuous, Guarantee::kSamples};
  static constexpr const char* what = "guarantee";
};

template <class Table, Of<Basis> B>
void describe(Table& t, B& b) {
  t.required("coefficients", b.coefficients);
  t.required("minimize_derivative", b.minimize_derivative);
  t.required("yaw_minimize_derivative", b.yaw_minimize_derivative);
}

template <class Table, Of<TimeOptimization> T>
void describe(Table& t, T& time) {
  t.required("optimize", time.optimize);
  t.optional("total", time.total);
  t.required("time_penalty", time.time_penalty);
  t.required("method", time.method);
  t.required("yaw_weight", time.yaw_weight);
  t.required("fastest", time.fastest);
}

template <class Table, Of<MotionLimits> L>
void describe(Table& t, L& limits) {
  t.optional("speed", limits.speed);
  t.optional("acceleration", limits.acceleration);
  t.optional("jerk", limits.jerk);
  t.required("thrust", limits.thrust);
  t.required("tilt", limits.tilt);
  t.required("samples", limits.samples);
  t.required("guarantee", limits.guarantee);
}

template <class Table, Of<CollisionOptions> C>
void describe(Table& t, C& c) {
  t.required("steps_per_segment", c.steps_per_segment);
  t.required("overlap", c.overlap);
  t.required("refine_points", c.refine_points);
  t.required("per_interval", c.per_interval);
  t.lenient("guarantee", c.guarantee);  // plan files from before it: the default
  t.required("margin", c.margin);
  t.required("time_limit_s", c.time_limit_s);
  t.required("node_limit", c.node_limit);
  t.required("relative_gap", c.relative_gap);
  t.required("shape", c.shape);  // the shape FCL checks
  t.required("check_resolution", c.check_resolution);
}

// A per-pair override of the separation rule (team.h): each distance optional.
template <class Table, Of<SeparationRule> R>
void describe(Table& t, R& r) {
  t.required("vehicles", r.vehicles);
  t.optional("horizontal", r.horizontal);
  t.optional("a_below_b", r.a_below_b);
  t.optional("b_below_a", r.b_below_a);
}

template <class Table, Of<TeamOptions> T>
void describe(Table& t, T& team) {
  t.required("joint", team.joint);
  t.required("downwash", team.downwash);
  t.required("separations", team.separations);
  t.required("max_pair_steps", team.max_pair_steps);
}

// §6.3.3 thresholds by derivative name, each optional.
template <class Table, Of<SafetyThresholds> S>
void describe(Table& t, S& s) {
  t.optional(derivative_name(1), s.velocity);
  t.optional(derivative_name(2), s.acceleration);
  t.optional(derivative_name(3), s.jerk);
  t.optional(derivative_name(4), s.snap);
}

}  // namespace snapplan::planner::field_table
