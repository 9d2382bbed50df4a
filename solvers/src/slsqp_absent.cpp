// minimize_with_slsqp in a build without NLopt (SNAPPLAN_WITH_NLOPT=OFF): validation refuses
// time.method "nlopt" there, so a call means a caller skipped it.
#include "snapplan/solvers/slsqp.h"

namespace snapplan::solvers {

SlsqpResult minimize_with_slsqp(const SlsqpProblem&, std::vector<double> start, const SlsqpOptions&) {
  return {.x = std::move(start),
          .value = 0.0,
          .converged = false,
          .message = "this snapplan was built without NLopt (SNAPPLAN_WITH_NLOPT=OFF)"};
}

}  // namespace snapplan::solvers
