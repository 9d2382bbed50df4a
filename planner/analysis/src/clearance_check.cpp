#include "snapplan/planner/analysis/clearance_check.h"

#include "snapplan/geometry/clearance.h"
#include "snapplan/planner/analysis/feasibility.h"
#include "snapplan/planner/model/vehicle_model.h"
#include "snapplan/planner/polynomial/bernstein.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace snapplan::planner {

int clearance_intervals(double duration, double relative_speed, double resolution) {
  constexpr double kMaxIntervals = 200000;
  const double wanted = std::ceil(duration * relative_speed / (2.0 * resolution));
  return static_cast<int>(std::isnan(wanted) ? kMaxIntervals : std::clamp(wanted, 1.0, kMaxIntervals));
}

namespace {

// ClearanceReport::certified. On a piece [t0, t1] the position lies in the hull of its
// control points b_j, so n_f · r(t) − S_f ≥ min_j n_f · b_j − S_f for S_f the face inflated
// by the box and margin, farthest over the piece: beyond that plane the box keeps the margin
// from the obstacle, plus the slack. A piece that certifies less than the margin is halved,
// up to kCertificateSplits times: the search may have split its intervals so
// (search_collisions), and the halves' hulls are tighter.

Eigen::Matrix3Xd piece_points(const std::array<BernsteinPolynomial, 3>& axes, double u0, double u1) {
  Eigen::Matrix3Xd points(3, axes[0].degree() + 1);
  for (int a = 0; a < 3; ++a) points.row(a) = axes[a].restricted(u0, u1).coefficients().transpose();
  return points;
}

// The clearance one obstacle leaves the piece [u0, u1] whose control points are `points`;
// the halves' control points are made only where they are needed.
double piece_clearance(const Obstacle& obstacle, const std::array<BernsteinPolynomial, 3>& axes,
                       const Eigen::Matrix3Xd& points, const Eigen::Vector3d& size, double margin,
                       double start, double span, double u0, double u1, int splits) {
  const Eigen::VectorXd offsets =
      obstacle.inflated_offsets(size, margin, start + u0 * span, start + u1 * span);
  const double clearance =
      margin + ((obstacle.shape.normals * points).rowwise().minCoeff() - offsets).maxCoeff();
  if (clearance >= margin || splits == 0) return clearance;
  const double middle = 0.5 * (u0 + u1);
  return std::min(piece_clearance(obstacle, axes, piece_points(axes, u0, middle), size, margin, start, span,
                                  u0, middle, splits - 1),
                  piece_clearance(obstacle, axes, piece_points(axes, middle, u1), size, margin, start, span,
                                  middle, u1, splits - 1));
}

double certified_clearance(const Problem& problem, const Eigen::Vector3d& size, const VehiclePlan& plan) {
  const CollisionOptions& options = problem.collision;
  const int pieces = options.steps_per_segment + 1;
  double certified = std::numeric_limits<double>::infinity();
  for (int w = 0; w < plan.axis(Axis::kX).segment_count(); ++w) {
    const double start = plan.axis(Axis::kX).knots()[w], span = plan.axis(Axis::kX).duration(w);
    std::array<BernsteinPolynomial, 3> axes;
    for (int a = 0; a < 3; ++a)
      axes[a] = BernsteinPolynomial::from_segment(plan.axis(static_cast<Axis>(a)), w, 0);
    for (int k = 0; k < pieces; ++k) {
      const double u0 = static_cast<double>(k) / pieces, u1 = static_cast<double>(k + 1) / pieces;
      const Eigen::Matrix3Xd points = piece_points(axes, u0, u1);  // once per piece, for every obstacle
      for (const Obstacle& obstacle : problem.obstacles)
        certified = std::min(certified, piece_clearance(obstacle, axes, points, size, options.margin, start,
                                                        span, u0, u1, kCertificateSplits));
    }
  }
  return certified;
}

}  // namespace

ClearanceReport check_clearance(const Problem& problem, const Vehicle& vehicle, const VehiclePlan& plan) {
  const CollisionOptions& options = problem.collision;
  const Eigen::Vector3d size(vehicle_model(vehicle).collision_box.data());
  std::vector<geometry::ConvexPolytope> shapes;
  double obstacle_speed = 0.0;  // the fastest any obstacle moves
  for (const Obstacle& obstacle : problem.obstacles) {
    shapes.push_back(obstacle.shape);
    obstacle_speed = std::max(obstacle_speed, Eigen::Vector3d(obstacle.velocity.data()).norm());
    for (size_t i = 1; i < obstacle.path.size(); ++i) {
      const Eigen::Vector3d step = Eigen::Vector3d(obstacle.path[i].second.data()) -
                                   Eigen::Vector3d(obstacle.path[i - 1].second.data());
      obstacle_speed =
          std::max(obstacle_speed, step.norm() / (obstacle.path[i].first - obstacle.path[i - 1].first));
    }
  }
  const geometry::ClearanceQuery query(options.shape, size, shapes);
  // ‖ṙ‖ ≤ ‖(max|ẋ|, max|ẏ|, max|ż|)‖ with certified per-axis peaks.
  double speed = 0.0;
  for (int a = 0; a < 3; ++a) speed += std::pow(certified_axis_peak(plan, static_cast<Axis>(a), 1), 2);
  const double relative_speed = std::sqrt(speed) + obstacle_speed;
  const double duration = plan.end_time() - plan.start_time();
  const int intervals = clearance_intervals(duration, relative_speed, options.check_resolution);
  ClearanceReport report;
  report.shape = options.shape;
  report.spacing = duration / intervals;
  report.clearance = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= intervals; ++i) {
    const double t = i == intervals ? plan.end_time() : plan.start_time() + i * report.spacing;
    const Eigen::Vector3d p = plan.position(t);
    ++report.samples;
    for (int o = 0; o < query.obstacles(); ++o) {
      const Eigen::Vector3d offset(problem.obstacles[o].offset(t).data());
      // Bounding boxes farther apart than the closest obstacle so far: neither a collision
      // nor a new minimum, no FCL query needed.
      if (const double far = query.bounding_distance(o, p, offset); far > 0.0 && far >= report.clearance)
        continue;
      const geometry::ClearanceQuery::Answer answer = query.query(o, p, offset);
      if (answer.collides && !report.collision) {
        report.collision = true;
        report.collision_time = t;
        report.collision_obstacle = problem.obstacles[o].id;
      }
      if (answer.distance < report.clearance) {
        report.clearance = answer.distance;
        report.time = t;
        report.obstacle = problem.obstacles[o].id;
      }
    }
  }
  report.lower_bound = report.clearance - relative_speed * report.spacing / 2.0;
  if (query.obstacles() > 0) report.certified = certified_clearance(problem, size, plan);
  // No sample collides, but neither bound excludes a touch between samples (the samples are
  // capped, or the plan passes closer than the resolution): the plan is not shown clear, so
  // it is a collision — as a pair whose distance bound is not positive (separation_check.h).
  if (!report.collision && !(report.lower_bound > 0.0) && !(report.certified > 0.0) &&
      query.obstacles() > 0) {
    report.collision = true;
    report.collision_time = report.time;
    report.collision_obstacle = report.obstacle;
  }
  return report;
}

}  // namespace snapplan::planner
