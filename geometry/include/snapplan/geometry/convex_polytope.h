#pragma once
// Convex polytopes {p : A p ≤ b} in ℝ³ (thesis §7.2.3: an obstacle's faces n_of · r ≤ s_of
// seen from outside), from half-spaces, boxes or vertices; configuration-space inflation by
// the vehicle's box; rigid translation for moving obstacles.
#include "snapplan/geometry/box.h"

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace snapplan::geometry {

struct ConvexPolytope {
  Eigen::Matrix<double, Eigen::Dynamic, 3> normals;  // A, one outward face normal per row (unit length)
  Eigen::VectorXd offsets;                           // b

  int faces() const { return static_cast<int>(normals.rows()); }
  // Faces normalised to unit normals; throws std::invalid_argument on a zero or non-finite
  // row, or mismatched sizes.
  static ConvexPolytope from_half_spaces(const Eigen::Matrix<double, Eigen::Dynamic, 3>& a,
                                         const Eigen::VectorXd& b);
  static ConvexPolytope from_box(const AxisAlignedBox& box);
  // The convex hull of at least 4 affinely independent points (every plane through three of
  // them with all points on one side is a face; each candidate plane is dropped at the first
  // points seen on both sides: about O(v³), O(v⁴) at worst, so a problem's vertex count is
  // limited, model/validation.h). Computed about the points' centroid: a hull far from the
  // origin is found as well as one at it. Throws std::invalid_argument when the points span
  // no volume.
  static ConvexPolytope from_vertices(const std::vector<Eigen::Vector3d>& vertices);

  // max over faces of (a·p − b): ≤ 0 inside, the distance outside along the worst face.
  double signed_face_distance(const Eigen::Vector3d& point) const;
  bool contains(const Eigen::Vector3d& point, double tolerance = 0.0) const {
    return signed_face_distance(point) <= tolerance;
  }
  // Every face pushed out by the support of the vehicle box (half-sizes l/2) and a margin:
  // b_f + Σ_a |n_fa| l_a/2 + margin. For a box obstacle this is exactly the Minkowski sum
  // with the vehicle box; for another polytope it contains the Minkowski sum (edges and
  // corners are not rounded), so avoiding it is sufficient, never wrong.
  ConvexPolytope inflated(const Eigen::Vector3d& vehicle_size, double margin) const;
  ConvexPolytope translated(const Eigen::Vector3d& offset) const;
};

}  // namespace snapplan::geometry
