#include "snapplan/planner/intercept.h"

#include "snapplan/planner/segment_times.h"

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

namespace snapplan::planner {

namespace {

// The spatial-scaling fast path (§6.2.2): with no inequalities, the velocity free at the
// intercept and every fixed derivative of the start zero, each axis's optimum is
// x₀ + Δ x̃(τ/T) for one unit solution x̃ (Δ = 1, T = 1), so J(T) = Σ_a Δ_a(T)² J̃_a / T^{2k−1}.
// The three J̃_a, from three unit problems; nullopt where the path does not apply.
std::optional<std::array<double, 3>> unit_costs(const Vehicle& vehicle, size_t index, const Basis& basis) {
  if (vehicle.has_inequalities() || vehicle.intercept->match_velocity) return std::nullopt;
  const Keyframe& start = vehicle.keyframes.front();
  for (int a = 0; a < 3; ++a)
    for (int order = 1; order <= kMaxFixedOrder; ++order)
      if (start.fixed[a][order] && *start.fixed[a][order] != 0.0) return std::nullopt;
  std::array<double, 3> costs{};
  for (int axis = 0; axis < 3; ++axis) {
    Vehicle unit = with_intercept(vehicle, start.time + 1.0, basis);
    for (int a = 0; a < 3; ++a) {
      unit.keyframes[0].fixed[a][0] = 0.0;
      unit.keyframes[1].fixed[a][0] = a == axis ? 1.0 : 0.0;
    }
    SegmentCostFunction function(unit, index, basis);
    const DurationGradient at = function.evaluate({1.0});
    if (!at.ok()) return std::nullopt;
    costs[axis] = at.cost;
  }
  return costs;
}

}  // namespace

InterceptChoice choose_intercept(const Vehicle& vehicle, size_t index, const Basis& basis, QpBackend backend,
                                 RefinementOptions refinement) {
  const Intercept& intercept = *vehicle.intercept;
  InterceptChoice choice;
  const std::optional<std::array<double, 3>> unit = unit_costs(vehicle, index, basis);
  if (unit) choice.evaluations = 3;
  const Eigen::Vector3d from(*vehicle.keyframes.front().fixed[0][0], *vehicle.keyframes.front().fixed[1][0],
                             *vehicle.keyframes.front().fixed[2][0]);
  auto cost = [&](double time) {
    if (unit) {
      const Eigen::Vector3d step = predict(intercept.target, time).position - from;
      const double duration = time - vehicle.keyframes.front().time;
      double J = 0.0;
      for (int a = 0; a < 3; ++a) J += step[a] * step[a] * (*unit)[a];
      return J / std::pow(duration, 2 * basis.minimize_derivative - 1) + intercept.time_penalty * time;
    }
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
