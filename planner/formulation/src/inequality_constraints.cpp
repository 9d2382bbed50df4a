#include "snapplan/planner/formulation/inequality_constraints.h"

#include "snapplan/planner/formulation/motion_limits.h"

#include <Eigen/Dense>

#include <algorithm>
#include <map>

namespace snapplan::planner {

RowCount initial_inequality_rows(const Vehicle& vehicle, size_t index, int coefficients) {
  RowCount count;
  std::map<std::string, long> by_source;
  for (const PointConstraint& family : point_constraints(vehicle, index)) {
    if (family.kind == ConstraintKind::kMotionLimit) continue;
    const long rows =
        family.guarantee == Guarantee::kSamples ? family.samples : coefficients - family.derivative;
    count.rows += rows;
    by_source[family.source] += rows;
  }
  for (const auto& [source, rows] : by_source)
    if (rows > count.largest_rows) count.largest = source, count.largest_rows = rows;
  return count;
}

std::vector<double> constraint_sample_times(double t0, double t1, int samples) {
  std::vector<double> times;
  for (int j = 1; j <= samples; ++j) times.push_back(t0 + (t1 - t0) * j / (samples + 1.0));
  return times;
}

std::vector<PointConstraint> point_constraints(const Vehicle& vehicle, size_t index) {
  std::vector<PointConstraint> result;
  const std::string path = "vehicles[" + std::to_string(index) + "]";
  const int segments = static_cast<int>(vehicle.keyframes.size()) - 1;
  for (size_t c = 0; c < vehicle.corridors.size(); ++c) {
    const Corridor& corridor = vehicle.corridors[c];
    Eigen::Vector3d start, end;
    for (int a = 0; a < 3; ++a) {
      start[a] = *vehicle.keyframes[corridor.segment].fixed[a][0];
      end[a] = *vehicle.keyframes[corridor.segment + 1].fixed[a][0];
    }
    const Eigen::Vector3d tangent = (end - start).normalized();
    const Eigen::Matrix3d projector = Eigen::Matrix3d::Identity() - tangent * tangent.transpose();
    for (int a = 0; a < 3; ++a)
      for (double sign : {1.0, -1.0}) {
        PointConstraint p{
            ConstraintKind::kCorridor,
            path + ".corridors[" + std::to_string(c) + "]",
            std::string(axis_name(a)) + " component, " + (sign > 0 ? "upper" : "lower") + " side",
            corridor.segment,
            0,
            {},
            0.0,
            corridor.samples,
            corridor.guarantee};
        for (int b = 0; b < 3; ++b) p.weights[b] = sign * projector(a, b);
        p.bound = corridor.half_width + sign * projector.row(a).dot(start);
        result.push_back(p);
      }
  }
  for (size_t q = 0; q < vehicle.polytopes.size(); ++q) {
    const PolytopeCorridor& polytope = vehicle.polytopes[q];
    for (size_t r = 0; r < polytope.normals.size(); ++r)
      result.push_back({ConstraintKind::kPolytope, path + ".polytopes[" + std::to_string(q) + "]",
                        "face " + std::to_string(r), polytope.segment, 0, polytope.normals[r],
                        polytope.offsets[r], polytope.samples, polytope.guarantee});
  }
  for (size_t i = 0; i < vehicle.bounds.size(); ++i) {
    const DerivativeBound& bound = vehicle.bounds[i];
    std::vector<int> on = bound.segments;
    if (on.empty())
      for (int w = 0; w < segments; ++w) on.push_back(w);
    for (int w : on)
      for (int a = 0; a < 3; ++a)
        for (bool upper : {true, false}) {
          const auto& limit = upper ? bound.max[a] : bound.min[a];
          if (!limit) continue;
          PointConstraint p{
              ConstraintKind::kDerivativeBound,
              path + ".bounds[" + std::to_string(i) + "]",
              std::string(axis_name(a)) + (upper ? " max" : " min") + ", segment " + std::to_string(w),
              w,
              bound.derivative,
              {},
              upper ? *limit : -*limit,
              bound.samples,
              bound.guarantee};
          p.weights[a] = upper ? 1.0 : -1.0;
          result.push_back(p);
        }
  }
  std::vector<PointConstraint> limits = motion_limit_constraints(vehicle, index);
  result.insert(result.end(), std::make_move_iterator(limits.begin()), std::make_move_iterator(limits.end()));
  return result;
}

ConstraintViolations dense_violation(const std::vector<PointConstraint>& constraints, const VehiclePlan& plan,
                                     int points_per_segment) {
  ConstraintViolations violations;
  for (const PointConstraint& p : constraints) {
    if (p.kind == ConstraintKind::kMotionLimit) continue;
    std::optional<double>& worst = p.kind == ConstraintKind::kCorridor   ? violations.corridor
                                   : p.kind == ConstraintKind::kPolytope ? violations.polytope
                                                                         : violations.derivative_bound;
    if (!worst) worst = 0.0;
    const double T = plan.axes[0].duration(p.segment);
    for (int j = 0; j < points_per_segment; ++j) {
      const double s = T * j / (points_per_segment - 1.0);
      double value = -p.bound;
      for (int a = 0; a < 3; ++a)
        if (p.weights[a] != 0.0)
          value += p.weights[a] * plan.axes[a].evaluate_segment(p.segment, s, p.derivative);
      worst = std::max(*worst, value);
    }
  }
  return violations;
}

}  // namespace snapplan::planner
