#include "snapplan/planner/formulation/constraint_family.h"

namespace snapplan::planner {

const char* to_string(ConstraintKind kind) {
  switch (kind) {
    case ConstraintKind::kCorridor:
      return "corridor";
    case ConstraintKind::kPolytope:
      return "polytope";
    case ConstraintKind::kDerivativeBound:
      return "derivative_bound";
    case ConstraintKind::kMotionLimit:
      return "motion_limit";
  }
  return "unknown";
}

}  // namespace snapplan::planner
