#include "snapplan/planner/segment_times.h"

#include "snapplan/planner/min_snap_problem.h"
#include "snapplan/planner/nondimensional.h"
#include "snapplan/solvers/equality_qp.h"

#include <stdexcept>

namespace snapplan::planner {

DurationGradient position_cost_gradient(const Vehicle& vehicle, const Basis& basis) {
  if (vehicle.has_inequalities())
    throw std::invalid_argument("position_cost_gradient: vehicles with inequalities are not supported yet");
  if (vehicle.keyframes.size() < 2) throw std::invalid_argument("position_cost_gradient: needs two keyframes");
  const NondimensionalFrame frame(vehicle.keyframes);
  const int k = basis.minimize_derivative;
  const auto legendre = LegendreBasis::get(basis.coefficients, k);
  DurationGradient result;
  result.gradient = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(frame.durations.size()));
  solvers::EqualityQpSolver solver({.ordering = solvers::KktOrdering::kBanded});
  for (int axis = 0; axis < 3; ++axis) {
    const MinSnapProblem problem(legendre, frame.durations, fixed_pattern(vehicle.keyframes, axis));
    const Eigen::MatrixXd values = problem.constraint_values(frame.fixed_values(vehicle.keyframes, axis));
    const solvers::EqualityQpResult solved = solver.solve(
        problem.hessian(), problem.constraint_matrix(), Eigen::MatrixXd::Zero(problem.variable_count(), 1), values);
    ++result.solves;
    if (!solved.optimal())
      throw std::invalid_argument(std::string("position_cost_gradient: axis ") + axis_name(axis) + ": " +
                                  solved.brief());
    const Eigen::VectorXd x = solved.primal.col(0);
    const double factor = frame.cost_factor(axis, k);  // β₂² α^{1−2k}
    result.cost += factor * 0.5 * x.dot(problem.hessian() * x);
    result.gradient += (factor / frame.time_unit) * problem.duration_gradient(x, solved.multipliers.col(0));
  }
  return result;
}

}  // namespace snapplan::planner
