#include "snapplan/solvers/slsqp.h"

#include <nlopt.hpp>

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace snapplan::solvers {

SlsqpResult minimize_with_slsqp(const SlsqpProblem& problem, std::vector<double> start,
                                const SlsqpOptions& options) {
  const size_t n = start.size();
  if (problem.lower.size() != n || problem.upper.size() != n || !problem.objective)
    throw std::invalid_argument("minimize_with_slsqp: bounds and start differ in size, or no objective");
  for (const auto& sum : problem.sums)
    if (sum.begin < 0 || sum.end > static_cast<int>(n) || sum.begin >= sum.end)
      throw std::invalid_argument("minimize_with_slsqp: a sum's range is outside the variables");
  nlopt::opt solver(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  solver.set_lower_bounds(problem.lower);
  solver.set_upper_bounds(problem.upper);
  auto sum_constraint = [](const std::vector<double>& x, std::vector<double>& gradient, void* data) {
    const auto& sum = *static_cast<const SlsqpProblem::RangeSum*>(data);
    if (!gradient.empty()) {
      std::fill(gradient.begin(), gradient.end(), 0.0);
      std::fill(gradient.begin() + sum.begin, gradient.begin() + sum.end, 1.0);
    }
    return std::accumulate(x.begin() + sum.begin, x.begin() + sum.end, 0.0) - sum.value;
  };
  std::vector<SlsqpProblem::RangeSum> sums = problem.sums;  // NLopt keeps pointers to them
  for (auto& sum : sums)
    solver.add_equality_constraint(sum_constraint, &sum, 1e-12 * std::max(1.0, std::abs(sum.value)));
  auto objective = [](const std::vector<double>& x, std::vector<double>& gradient, void* data) {
    return (*static_cast<const SlsqpProblem*>(data)).objective(x, gradient);
  };
  solver.set_min_objective(objective, const_cast<SlsqpProblem*>(&problem));
  solver.set_ftol_rel(options.relative_tolerance);
  solver.set_xtol_rel(1e-12);
  solver.set_maxeval(std::max(1, options.max_evaluations));
  SlsqpResult result;
  try {
    const nlopt::result status = solver.optimize(start, result.value);
    result.converged = status != nlopt::MAXEVAL_REACHED && status != nlopt::MAXTIME_REACHED;
    result.message = result.converged ? "converged" : "evaluation limit";
  } catch (const nlopt::roundoff_limited&) {
    result.converged = true;
    result.message = "no progress at machine precision";
  } catch (const std::exception& error) {
    result.message = std::string("NLopt: ") + error.what();
  }
  result.x = std::move(start);
  return result;
}

}  // namespace snapplan::solvers
