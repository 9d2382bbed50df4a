#include "snapplan/planner/analysis/separation_check.h"

#include "snapplan/geometry/box.h"
#include "snapplan/geometry/clearance.h"
#include "snapplan/planner/analysis/clearance_check.h"
#include "snapplan/planner/analysis/feasibility.h"
#include "snapplan/planner/model/vehicle_model.h"
#include "snapplan/planner/polynomial/bernstein.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>

namespace snapplan::planner {

namespace {

// ‖ṙ‖ ≤ ‖(max|ẋ|, max|ẏ|, max|ż|)‖ with certified per-axis peaks.
double peak_speed(const VehiclePlan& plan) {
  double squares = 0.0;
  for (int a = 0; a < 3; ++a) squares += std::pow(certified_axis_peak(plan, static_cast<Axis>(a), 1), 2);
  return std::sqrt(squares);
}

Eigen::Vector3d collision_box(const Vehicle& vehicle) {
  return Eigen::Vector3d(vehicle_model(vehicle).collision_box.data());
}

// The collision steps of a plan (collision_steps of the vehicle, at the plan's own times,
// which fitting may have scaled) within [start, end], with start and end.
std::vector<double> step_times(const VehiclePlan& plan, int steps_per_segment, double start, double end) {
  std::vector<double> times{start, end};
  const PiecewisePolynomial& x = plan.axis(Axis::kX);
  for (int w = 0; w < x.segment_count(); ++w)
    for (int k = 0; k <= steps_per_segment; ++k) {
      const double t = x.knots()[w] + x.duration(w) * k / (steps_per_segment + 1);
      if (t > start && t < end) times.push_back(t);
    }
  return times;
}

// PairSeparation::certified_slack: per interval, max over the rule's sides of min over the
// control points of r_a − r_b.
double certified_slack(const Separation& rule, int steps_per_segment, const VehiclePlan& a,
                       const VehiclePlan& b, double start, double end) {
  std::vector<double> times = step_times(a, steps_per_segment, start, end);
  const std::vector<double> more = step_times(b, steps_per_segment, start, end);
  times.insert(times.end(), more.begin(), more.end());
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end(),
                          [](double s, double t) { return t - s <= 1e-12 * std::max(1.0, std::abs(t)); }),
              times.end());
  // Each segment's position in Bernstein form, once per plan (intervals and their halves
  // only restrict it).
  auto bernstein_forms = [](const VehiclePlan& plan) {
    std::vector<std::array<BernsteinPolynomial, 3>> forms(plan.axis(Axis::kX).segment_count());
    for (size_t w = 0; w < forms.size(); ++w)
      for (int axis = 0; axis < 3; ++axis)
        forms[w][axis] =
            BernsteinPolynomial::from_segment(plan.axis(static_cast<Axis>(axis)), static_cast<int>(w), 0);
    return forms;
  };
  const auto forms_a = bernstein_forms(a), forms_b = bernstein_forms(b);
  auto control_points = [](const VehiclePlan& plan,
                           const std::vector<std::array<BernsteinPolynomial, 3>>& forms, double t0,
                           double t1) {
    const PiecewisePolynomial& x = plan.axis(Axis::kX);
    const int w = x.segment_at(0.5 * (t0 + t1));
    const double u0 = (t0 - x.knots()[w]) / x.duration(w), u1 = (t1 - x.knots()[w]) / x.duration(w);
    Eigen::Matrix3Xd points(3, x.basis().coefficients());
    for (int axis = 0; axis < 3; ++axis)
      points.row(axis) = forms[w][axis]
                             .restricted(std::clamp(u0, 0.0, 1.0), std::clamp(u1, 0.0, 1.0))
                             .coefficients()
                             .transpose();
    return points;
  };
  // Per interval, halved up to kCertificateSplits times where it certifies a negative slack
  // (as the clearance certificate is: the search may have split its intervals).
  std::function<double(double, double, int)> interval_slack = [&](double t0, double t1, int splits) {
    const Eigen::Matrix3Xd d = control_points(a, forms_a, t0, t1) - control_points(b, forms_b, t0, t1);
    const double sides[] = {d.row(0).minCoeff() - rule.horizontal, -d.row(0).maxCoeff() - rule.horizontal,
                            d.row(1).minCoeff() - rule.horizontal, -d.row(1).maxCoeff() - rule.horizontal,
                            d.row(2).minCoeff() - rule.b_below_a,  -d.row(2).maxCoeff() - rule.a_below_b};
    const double slack = *std::max_element(std::begin(sides), std::end(sides));
    if (slack >= 0.0 || splits == 0) return slack;
    const double middle = 0.5 * (t0 + t1);
    return std::min(interval_slack(t0, middle, splits - 1), interval_slack(middle, t1, splits - 1));
  };
  double certified = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < times.size(); ++i)
    certified = std::min(certified, interval_slack(times[i], times[i + 1], kCertificateSplits));
  return certified;
}

PairSeparation check_pair(const Problem& problem, size_t a, size_t b, const VehiclePlan& plan_a,
                          const VehiclePlan& plan_b, double start, double end) {
  const CollisionOptions& options = problem.collision;
  const Eigen::Vector3d size_b = collision_box(problem.vehicles[b]);
  const geometry::ConvexPolytope box_b = geometry::ConvexPolytope::from_box({-0.5 * size_b, 0.5 * size_b});
  const geometry::ClearanceQuery query(options.shape, collision_box(problem.vehicles[a]), {box_b});
  const double relative_speed = peak_speed(plan_a) + peak_speed(plan_b);
  const int intervals = clearance_intervals(end - start, relative_speed, options.check_resolution);
  PairSeparation pair;
  pair.a = problem.vehicles[a].id;
  pair.b = problem.vehicles[b].id;
  pair.rule = separation(problem, a, b);
  pair.spacing = (end - start) / intervals;
  pair.distance = pair.slack = std::numeric_limits<double>::infinity();
  bool touched = false;
  for (int i = 0; i <= intervals; ++i) {
    const double t = i == intervals ? end : start + i * pair.spacing;
    const Eigen::Vector3d p = plan_a.position(t), q = plan_b.position(t);
    ++pair.samples;
    if (const double slack = separation_slack(pair.rule, p - q); slack < pair.slack) {
      pair.slack = slack;
      pair.slack_time = t;
    }
    // Bounding boxes farther apart than the closest so far: no new minimum, no FCL query.
    if (const double far = query.bounding_distance(0, p, q); far > 0.0 && far >= pair.distance) continue;
    const geometry::ClearanceQuery::Answer answer = query.query(0, p, q);
    touched |= answer.collides;
    if (answer.distance < pair.distance) {
      pair.distance = answer.distance;
      pair.distance_time = t;
    }
  }
  const double motion = relative_speed * pair.spacing / 2.0;
  pair.distance_bound = pair.distance - motion;
  pair.slack_bound = pair.slack - motion;
  pair.certified_slack = certified_slack(pair.rule, options.steps_per_segment, plan_a, plan_b, start, end);
  pair.collision = touched || pair.distance_bound <= 0.0 || pair.slack < -options.margin;
  return pair;
}

}  // namespace

std::vector<PairSeparation> check_separations(const Problem& problem, const std::vector<VehiclePlan>& plans) {
  std::vector<PairSeparation> pairs;
  for (size_t a = 0; a < plans.size(); ++a)
    for (size_t b = a + 1; b < plans.size(); ++b) {
      const double start = std::max(plans[a].start_time(), plans[b].start_time());
      const double end = std::min(plans[a].end_time(), plans[b].end_time());
      if (end > start) pairs.push_back(check_pair(problem, a, b, plans[a], plans[b], start, end));
    }
  return pairs;
}

}  // namespace snapplan::planner
