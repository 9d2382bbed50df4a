#include "snapplan/planner/model/team.h"

#include "snapplan/planner/model/vehicle_model.h"

#include <algorithm>
#include <cmath>

namespace snapplan::planner {

namespace {

// "Similar": the smaller span is at least this fraction of the larger (§7.3.2).
constexpr double kSimilarSize = 0.9;

// How far a must stay below b by default.
double default_below(const VehicleModel& a, const VehicleModel& b, double margin, double downwash) {
  const double span_a = std::max(a.collision_box[0], a.collision_box[1]);
  const double span_b = std::max(b.collision_box[0], b.collision_box[1]);
  const double boxes = 0.5 * (a.collision_box[2] + b.collision_box[2]) + margin;
  return span_b >= kSimilarSize * span_a ? boxes + downwash * span_b : boxes;
}

}  // namespace

std::vector<double> collision_steps(const Vehicle& vehicle, int steps_per_segment) {
  std::vector<double> steps;
  const auto& keyframes = vehicle.keyframes;
  for (size_t w = 0; w + 1 < keyframes.size(); ++w) {
    const double t0 = keyframes[w].time, t1 = keyframes[w + 1].time;
    for (int k = 0; k <= steps_per_segment; ++k)
      steps.push_back(t0 + (t1 - t0) * k / (steps_per_segment + 1));
  }
  steps.push_back(keyframes.back().time);
  return steps;
}

std::vector<EnforcedTime> separation_times(const Vehicle& a, const Vehicle& b, int steps_per_segment,
                                           int refine_points) {
  return with_refinement(
      common_steps(collision_steps(a, steps_per_segment), collision_steps(b, steps_per_segment)),
      refine_points);
}

std::vector<double> common_steps(const std::vector<double>& steps_a, const std::vector<double>& steps_b) {
  const double start = std::max(steps_a.front(), steps_b.front());
  const double end = std::min(steps_a.back(), steps_b.back());
  if (!(end > start)) return {};
  std::vector<double> steps;
  for (const auto* own : {&steps_a, &steps_b})
    for (double t : *own)
      if (t >= start && t <= end) steps.push_back(t);
  std::sort(steps.begin(), steps.end());
  steps.erase(
      std::unique(steps.begin(), steps.end(),
                  [](double s, double t) { return std::abs(s - t) <= 1e-12 * std::max(1.0, std::abs(t)); }),
      steps.end());
  return steps;
}

std::vector<EnforcedTime> with_refinement(const std::vector<double>& steps, int refine_points) {
  std::vector<EnforcedTime> times;
  for (size_t i = 0; i < steps.size(); ++i) {
    times.push_back({steps[i], true});
    if (i + 1 == steps.size()) break;
    for (int j = 1; j <= refine_points; ++j)
      times.push_back({steps[i] + (steps[i + 1] - steps[i]) * j / (refine_points + 1), false});
  }
  return times;
}

bool plans_as_team(const Problem& problem) { return problem.team.joint && problem.vehicles.size() >= 2; }

Separation separation(const Problem& problem, size_t a, size_t b) {
  const VehicleModel model_a = vehicle_model(problem.vehicles[a]);
  const VehicleModel model_b = vehicle_model(problem.vehicles[b]);
  const double margin = problem.collision.margin;
  const double downwash = problem.team.downwash;
  Separation rule;
  rule.horizontal = margin;
  for (int axis = 0; axis < 2; ++axis)
    rule.horizontal =
        std::max(rule.horizontal, 0.5 * (model_a.collision_box[axis] + model_b.collision_box[axis]) + margin);
  rule.a_below_b = default_below(model_a, model_b, margin, downwash);
  rule.b_below_a = default_below(model_b, model_a, margin, downwash);
  const std::string& id_a = problem.vehicles[a].id;
  const std::string& id_b = problem.vehicles[b].id;
  for (const SeparationRule& given : problem.team.separations) {
    if (given.vehicles.size() != 2) continue;
    const bool forward = given.vehicles[0] == id_a && given.vehicles[1] == id_b;
    const bool backward = given.vehicles[0] == id_b && given.vehicles[1] == id_a;
    if (!forward && !backward) continue;
    if (given.horizontal) rule.horizontal = *given.horizontal;
    if (given.a_below_b) (forward ? rule.a_below_b : rule.b_below_a) = *given.a_below_b;
    if (given.b_below_a) (forward ? rule.b_below_a : rule.a_below_b) = *given.b_below_a;
  }
  return rule;
}

double separation_slack(const Separation& rule, const Eigen::Vector3d& p) {
  return std::max({std::abs(p.x()) - rule.horizontal, std::abs(p.y()) - rule.horizontal,
                   p.z() - rule.b_below_a, -p.z() - rule.a_below_b});
}

}  // namespace snapplan::planner
