#include "snapplan/planner/intercept.h"

#include "snapplan/planner/segment_times.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace snapplan::planner {

InterceptChoice choose_intercept(const Vehicle& vehicle, size_t index, const Basis& basis, QpBackend backend,
                                 RefinementOptions refinement) {
  const Intercept& intercept = *vehicle.intercept;
  InterceptChoice choice;
  auto cost = [&](double time) {
    ++choice.evaluations;
    const Vehicle candidate = with_intercept(vehicle, time, basis);
    SegmentCostFunction function(candidate, index, basis, backend, refinement);
    const DurationGradient at = function.evaluate({time - candidate.keyframes.front().time});
    if (at.status == PlanStatus::kInfeasible) return std::numeric_limits<double>::infinity();
    if (!at.ok()) throw std::runtime_error(at.message);
    return at.cost + intercept.time_penalty * time;
  };
  const double start = intercept.window_start, span = intercept.window_end - intercept.window_start;
  const int samples = intercept.samples;
  std::vector<double> times, costs;
  try {
    for (int i = 0; i < samples; ++i) {
      times.push_back(start + span * i / (samples - 1));
      costs.push_back(cost(times.back()));
    }
    int best = 0;
    for (int i = 1; i < samples; ++i)
      if (costs[i] < costs[best]) best = i;
    if (!std::isfinite(costs[best])) {
      choice.status = PlanStatus::kInfeasible;
      choice.message = "vehicle \"" + vehicle.id + "\": no intercept time in the window [" +
                       std::to_string(start) + ", " + std::to_string(start + span) +
                       "] s lets its constraints hold (" + std::to_string(samples) + " times tried)";
      return choice;
    }
    // Golden section on [t_{best−1}, t_{best+1}] (clamped to the window).
    double low = times[std::max(best - 1, 0)], high = times[std::min(best + 1, samples - 1)];
    const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
    double a = high - ratio * (high - low), b = low + ratio * (high - low);
    double cost_a = cost(a), cost_b = cost(b);
    while (high - low > 1e-6 * span) {
      if (cost_a < cost_b) {
        high = b, b = a, cost_b = cost_a;
        a = high - ratio * (high - low), cost_a = cost(a);
      } else {
        low = a, a = b, cost_a = cost_b;
        b = low + ratio * (high - low), cost_b = cost(b);
      }
    }
    choice.time = cost_a < cost_b ? a : b;
    double objective = std::min(cost_a, cost_b);
    if (costs[best] < objective) choice.time = times[best], objective = costs[best];
    choice.cost = objective - intercept.time_penalty * choice.time;
  } catch (const std::runtime_error& e) {
    choice.status = PlanStatus::kSolverFailed;
    choice.message = e.what();
    return choice;
  }
  choice.status = PlanStatus::kOptimal;
  return choice;
}

}  // namespace snapplan::planner
