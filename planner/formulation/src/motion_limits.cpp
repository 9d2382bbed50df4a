#include "snapplan/planner/formulation/motion_limits.h"

#include "snapplan/planner/model/vehicle_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace snapplan::planner {
namespace {

struct SphereDirections {
  std::vector<Eigen::Vector3d> directions;
  double inner_ratio = 0.0;
};

// The icosahedron's vertices (cyclic permutations of (0, ±1, ±φ)) and faces, each face split in
// four at its edges' midpoints twice, then ρ from the polar vertices (see the header).
SphereDirections make_sphere_directions() {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  SphereDirections s;
  for (const auto& v : std::vector<Eigen::Vector3d>{{-1, phi, 0},
                                                    {1, phi, 0},
                                                    {-1, -phi, 0},
                                                    {1, -phi, 0},
                                                    {0, -1, phi},
                                                    {0, 1, phi},
                                                    {0, -1, -phi},
                                                    {0, 1, -phi},
                                                    {phi, 0, -1},
                                                    {phi, 0, 1},
                                                    {-phi, 0, -1},
                                                    {-phi, 0, 1}})
    s.directions.push_back(v.normalized());
  std::vector<std::array<int, 3>> faces{{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                        {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                        {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                        {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < 2; ++level) {
    std::map<std::pair<int, int>, int> midpoints;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto [it, added] = midpoints.try_emplace(key, static_cast<int>(s.directions.size()));
      if (added) s.directions.push_back((s.directions[a] + s.directions[b]).normalized());
      return it->second;
    };
    std::vector<std::array<int, 3>> split;
    for (const auto& [a, b, c] : faces) {
      const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      split.insert(split.end(), {{a, ab, ca}, {b, bc, ab}, {c, ca, bc}, {ab, bc, ca}});
    }
    faces = std::move(split);
  }
  double farthest = 0.0;
  for (const auto& face : faces) {
    Eigen::Matrix3d rows;
    for (int i = 0; i < 3; ++i) rows.row(i) = s.directions[face[i]].transpose();
    const Eigen::Vector3d vertex = rows.partialPivLu().solve(Eigen::Vector3d::Ones());
    for (const Eigen::Vector3d& d : s.directions)
      if (d.dot(vertex) > 1.0 + 1e-12) throw std::logic_error("sphere_directions: a face is not on the hull");
    farthest = std::max(farthest, vertex.norm());
  }
  s.inner_ratio = 1.0 / farthest;
  if (s.directions.size() != static_cast<size_t>(kNormLimitPlanes))
    throw std::logic_error("sphere_directions: not the kNormLimitPlanes that validation counts");
  return s;
}

const SphereDirections& directions() {
  static const SphereDirections s = make_sphere_directions();
  return s;
}

std::string vector_text(const Eigen::Vector3d& d) {
  char text[64];
  std::snprintf(text, sizeof text, "(%.3f, %.3f, %.3f)", d.x(), d.y(), d.z());
  return text;
}

}  // namespace

const std::vector<Eigen::Vector3d>& sphere_directions() { return directions().directions; }
double sphere_inner_ratio() { return directions().inner_ratio; }

std::vector<PointConstraint> motion_limit_constraints(const Vehicle& vehicle, size_t index) {
  std::vector<PointConstraint> result;
  const MotionLimits& limits = vehicle.limits;
  if (!limits.any()) return result;
  const std::string source = "vehicles[" + std::to_string(index) + "].limits.";
  const int segments = static_cast<int>(vehicle.keyframes.size()) - 1;
  auto add = [&](const std::string& name, const std::string& side, int derivative,
                 const Eigen::Vector3d& weights, double bound) {
    for (int w = 0; w < segments; ++w)
      result.push_back({ConstraintKind::kMotionLimit,
                        source + name,
                        side + ", segment " + std::to_string(w),
                        w,
                        derivative,
                        {weights.x(), weights.y(), weights.z()},
                        bound,
                        limits.samples,
                        limits.guarantee});
  };
  const double rho = sphere_inner_ratio();
  auto add_ball = [&](const std::string& name, int derivative, double radius, double gravity) {
    for (const Eigen::Vector3d& d : sphere_directions())
      add(name, "direction " + vector_text(d), derivative, d, rho * radius - gravity * d.z());
  };
  if (limits.speed) add_ball("speed", 1, *limits.speed, 0.0);
  if (limits.acceleration) add_ball("acceleration", 2, *limits.acceleration, 0.0);
  if (limits.jerk) add_ball("jerk", 3, *limits.jerk, 0.0);
  if (!limits.thrust && !limits.tilt) return result;
  const VehicleModel model = vehicle_model(vehicle);
  if (limits.thrust) {
    add_ball("thrust", 2, 4.0 * model.max_rotor_thrust() / model.mass, kGravity);
    add("thrust", "minimum", 2, -Eigen::Vector3d::UnitZ(),
        kGravity - 4.0 * model.min_rotor_thrust() / model.mass);
  }
  if (limits.tilt && model.max_tilt < std::numbers::pi / 2) {
    const double slope = std::cos(std::numbers::pi / kConeSides) * std::tan(model.max_tilt);
    for (int j = 0; j < kConeSides; ++j) {
      const double angle = 2.0 * std::numbers::pi * j / kConeSides;
      const Eigen::Vector3d weights(std::cos(angle), std::sin(angle), -slope);
      add("tilt", "side " + std::to_string(j), 2, weights, slope * kGravity);
    }
  }
  return result;
}

std::optional<double> motion_limit_excess(const Vehicle& vehicle, const VehiclePlan& plan,
                                          int points_per_segment) {
  const MotionLimits& limits = vehicle.limits;
  if (!limits.any()) return std::nullopt;
  const VehicleModel model = vehicle_model(vehicle);
  const double max_thrust = 4.0 * model.max_rotor_thrust() / model.mass;
  const double min_thrust = 4.0 * model.min_rotor_thrust() / model.mass;
  const double max_slope = model.max_tilt < std::numbers::pi / 2 ? std::tan(model.max_tilt) : 0.0;
  double worst = 0.0;
  auto exceed = [&worst](double value, double limit) { worst = std::max(worst, value / limit - 1.0); };
  for (int w = 0; w < plan.axes[0].segment_count(); ++w) {
    const double T = plan.axes[0].duration(w);
    for (int j = 0; j < points_per_segment; ++j) {
      const double s = T * j / (points_per_segment - 1.0);
      auto at = [&](int order) {
        Eigen::Vector3d value;
        for (int a = 0; a < 3; ++a) value[a] = plan.axes[a].evaluate_segment(w, s, order);
        return value;
      };
      if (limits.speed) exceed(at(1).norm(), *limits.speed);
      if (limits.jerk) exceed(at(3).norm(), *limits.jerk);
      const Eigen::Vector3d acceleration = at(2), thrust = acceleration + kGravity * Eigen::Vector3d::UnitZ();
      if (limits.acceleration) exceed(acceleration.norm(), *limits.acceleration);
      if (limits.thrust) {
        exceed(thrust.norm(), max_thrust);
        if (min_thrust > 0.0) worst = std::max(worst, (min_thrust - thrust.z()) / min_thrust);
      }
      if (limits.tilt && max_slope > 0.0)
        worst = std::max(worst,
                         thrust.z() > 0.0 ? thrust.head<2>().norm() / (max_slope * thrust.z()) - 1.0 : 1.0);
    }
  }
  return std::max(worst, 0.0);
}

}  // namespace snapplan::planner
