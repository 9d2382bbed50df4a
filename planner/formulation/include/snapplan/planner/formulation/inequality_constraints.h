#pragma once
// The inequality constraints of a vehicle (corridors §6.2.1, polytopes, derivative bounds) in
// one form: linear inequalities on one derivative of the position at a time,
//
//     Σ_a w_a · dᵈr_a/dtᵈ(t) ≤ bound        for t on the family's segment,          (P)
//
// enforced by the QP on the whole segment (Guarantee::kContinuous: control points on
// sub-intervals) or at the family's sample times (kSamples), and checked densely afterwards. A
// Mellinger corridor gives six such families per segment: ±(I − t tᵀ)_a · (r − r_i) ≤ d_i for
// each world axis a, with t the unit vector from keyframe i to i+1.
#include "snapplan/planner/formulation/constraint_family.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"

#include <array>
#include <string>
#include <vector>

namespace snapplan::planner {

// Every family (P) of vehicle `index` of a validated problem, its limits (motion_limits.h) last.
std::vector<PointConstraint> point_constraints(const Vehicle& vehicle, size_t index);

// The inequality rows a vehicle's QP starts with, before any refinement: per family its
// samples (Guarantee::kSamples) or the control points of its one first interval
// (kContinuous: `coefficients` − d for a derivative d), motion limits left out (they are
// taken in lazily, solve_refined). `largest` is set to the source contributing most, with its
// rows. What the planner's work limit counts before it builds anything (PlanOptions).
struct RowCount {
  long rows = 0;
  std::string largest;
  long largest_rows = 0;
};
RowCount initial_inequality_rows(const Vehicle& vehicle, size_t index, int coefficients);

// The sample times of a family on a segment [t0, t1]: t0 + j/(samples+1)(t1 − t0), j = 1..samples.
std::vector<double> constraint_sample_times(double t0, double t1, int samples);

// Worst violation max(0, Σ w_a r_a⁽ᵈ⁾(t) − bound) of each kind over `points_per_segment`
// equally spaced times per segment (ends included) — between the samples too. Motion limits
// are skipped: motion_limit_excess measures them on their true norms.
ConstraintViolations dense_violation(const std::vector<PointConstraint>& constraints, const VehiclePlan& plan,
                                     int points_per_segment);

}  // namespace snapplan::planner
