#pragma once
// Axis-aligned box {p : min ≤ p ≤ max} in ℝ³ (the thesis's obstacle and vehicle prism,
// §7.2.3), world frame, metres.
#include <Eigen/Dense>

namespace snapplan::geometry {

struct AxisAlignedBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();

  bool valid() const { return min.allFinite() && max.allFinite() && (min.array() <= max.array()).all(); }
  bool contains(const Eigen::Vector3d& point) const {
    return (point.array() >= min.array()).all() && (point.array() <= max.array()).all();
  }
  // The configuration-space obstacle for a vehicle box of the given full side lengths
  // (l_x, l_y, l_z) plus a margin on every side.
  AxisAlignedBox inflated(const Eigen::Vector3d& vehicle_size, double margin) const {
    const Eigen::Vector3d grow = 0.5 * vehicle_size + Eigen::Vector3d::Constant(margin);
    return {min - grow, max + grow};
  }
};

}  // namespace snapplan::geometry
