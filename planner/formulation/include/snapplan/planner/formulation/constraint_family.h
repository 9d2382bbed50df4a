#pragma once
// One family (P) of inequality_constraints.h: Σ_a w_a · dᵈr_a/dtᵈ(t) ≤ bound on one segment,
// with where it comes from. Apart from the functions that make and check families, so that
// each kind's maker (motion_limits.h) and the list of all (point_constraints) need not see
// each other.
#include "snapplan/planner/model/problem.h"

#include <array>
#include <string>

namespace snapplan::planner {

enum class ConstraintKind { kCorridor = 0, kPolytope = 1, kDerivativeBound = 2, kMotionLimit = 3 };
const char* to_string(ConstraintKind kind);

struct PointConstraint {
  ConstraintKind kind;
  std::string source;  // the problem field, e.g. "vehicles[0].corridors[1]"
  std::string side;    // which of its inequalities, e.g. "y component, upper side"
  int segment = 0;
  int derivative = 0;
  std::array<double, 3> weights{};
  double bound = 0.0;
  int samples = kDefaultSamples;
  Guarantee guarantee = Guarantee::kContinuous;
};

}  // namespace snapplan::planner
