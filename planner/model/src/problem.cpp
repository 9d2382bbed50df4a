#include "snapplan/planner/model/problem.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace snapplan::planner {

const char* derivative_name(int order) {
  static const char* const names[] = {"position", "velocity", "acceleration", "jerk", "snap"};
  return order >= 0 && order <= 4 ? names[order] : "?";
}

const char* yaw_derivative_name(int order) {
  static const char* const names[] = {"yaw", "yaw_rate", "yaw_acceleration"};
  return order >= 0 && order <= 2 ? names[order] : "?";
}

const char* axis_name(int axis) {
  static constexpr const char* kNames[kAxisCount] = {"x", "y", "z", "yaw"};
  return kNames[axis];
}

std::string_view to_string(Guarantee guarantee) {
  return guarantee == Guarantee::kContinuous ? "continuous" : "samples";
}

const char* to_string(SegmentTimeMethod method) {
  switch (method) {
    case SegmentTimeMethod::kFiniteDifference:
      return "finite_difference";
    case SegmentTimeMethod::kGradient:
      return "gradient";
    case SegmentTimeMethod::kLbfgs:
      return "lbfgs";
    case SegmentTimeMethod::kNlopt:
      return "nlopt";
  }
  return "unknown";
}

Vehicle initial_timing(const Vehicle& vehicle, const TimeOptimization& time) {
  if (!time.total) return vehicle;
  Vehicle scaled = vehicle;
  auto& keyframes = scaled.keyframes;
  const int m = static_cast<int>(keyframes.size()) - 1;
  const double t0 = keyframes.front().time;
  const double end = t0 + *time.total;
  // Between consecutive anchors (t_0, pinned keyframes, the new end), the keyframes keep
  // their relative positions.
  std::vector<int> anchors{0};
  for (int i = 1; i < m; ++i)
    if (keyframes[i].time_fixed) anchors.push_back(i);
  anchors.push_back(m);
  std::vector<double> original;
  for (const Keyframe& keyframe : vehicle.keyframes) original.push_back(keyframe.time);
  keyframes[m].time = end;
  for (size_t a = 0; a + 1 < anchors.size(); ++a) {
    const int i0 = anchors[a], i1 = anchors[a + 1];
    const double scale = (keyframes[i1].time - keyframes[i0].time) / (original[i1] - original[i0]);
    for (int i = i0 + 1; i < i1; ++i)
      keyframes[i].time = keyframes[i0].time + scale * (original[i] - original[i0]);
  }
  return scaled;
}

std::string to_string(const ValidationError& error) {
  return (error.path.empty() ? std::string("(problem)") : error.path) + ": " + error.reason;
}

const std::optional<double>& SafetyThresholds::of_order(int derivative) const {
  switch (derivative) {
    case 1:
      return velocity;
    case 2:
      return acceleration;
    case 3:
      return jerk;
    case 4:
      return snap;
  }
  throw std::invalid_argument("safety thresholds exist for derivative orders 1 to 4");
}

std::array<double, 3> Obstacle::offset(double time) const {
  std::array<double, 3> at{};
  if (path.empty()) {
    for (int a = 0; a < 3; ++a) at[a] = velocity[a] * time;
    return at;
  }
  if (time <= path.front().first) return path.front().second;
  if (time >= path.back().first) return path.back().second;
  size_t i = 1;
  while (path[i].first < time) ++i;
  const double u = (time - path[i - 1].first) / (path[i].first - path[i - 1].first);
  for (int a = 0; a < 3; ++a) at[a] = (1 - u) * path[i - 1].second[a] + u * path[i].second[a];
  return at;
}

Eigen::VectorXd Obstacle::inflated_offsets(const Eigen::Vector3d& size, double margin, double t0,
                                           double t1) const {
  Eigen::VectorXd farthest = at(t0).inflated(size, margin).offsets;
  if (velocity == std::array<double, 3>{} && path.empty()) return farthest;
  farthest = farthest.cwiseMax(at(t1).inflated(size, margin).offsets);
  for (const auto& [t, offset] : path)
    if (t > t0 && t < t1) farthest = farthest.cwiseMax(at(t).inflated(size, margin).offsets);
  return farthest;
}

void apply_end_defaults(Keyframe& keyframe, const GivenValues& given, const Basis& basis) {
  for (int axis = 0; axis < kAxisCount; ++axis) {
    const bool yaw = axis == static_cast<int>(Axis::kYaw);
    const int first = yaw ? 0 : 1;              // yaw itself rests at 0; a position never has a default
    const int last = yaw ? 2 : kMaxFixedOrder;  // keyframes fix yaw up to its acceleration
    for (int order = first; order < basis.minimized_derivative(axis) && order <= last; ++order)
      if (!given[axis][order]) keyframe.fixed[axis][order] = 0.0;
  }
}

}  // namespace snapplan::planner
