#include "snapplan/geometry/convex_polytope.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace snapplan::geometry {

ConvexPolytope ConvexPolytope::from_half_spaces(const Eigen::Matrix<double, Eigen::Dynamic, 3>& a,
                                                const Eigen::VectorXd& b) {
  if (a.rows() != b.size() || a.rows() == 0)
    throw std::invalid_argument("a polytope needs as many offsets as faces, and a face");
  ConvexPolytope polytope{a, b};
  for (int f = 0; f < polytope.faces(); ++f) {
    const double norm = a.row(f).norm();
    if (!(norm > 0.0) || !std::isfinite(norm) || !std::isfinite(b[f]))
      throw std::invalid_argument("face " + std::to_string(f) + " has a zero or non-finite normal or offset");
    // A normal already of unit length (to a few ulps: what a division by its norm leaves)
    // is kept as given, so that faces read back from a problem or request written from this
    // polytope are the same numbers (a second division would move the last bit).
    if (std::abs(norm - 1.0) <= 4.0 * std::numeric_limits<double>::epsilon()) continue;
    polytope.normals.row(f) /= norm;
    polytope.offsets[f] /= norm;
  }
  return polytope;
}

ConvexPolytope ConvexPolytope::from_box(const AxisAlignedBox& box) {
  Eigen::Matrix<double, 6, 3> a;
  Eigen::Matrix<double, 6, 1> b;
  for (int axis = 0; axis < 3; ++axis) {
    a.row(2 * axis) = Eigen::RowVector3d::Unit(axis);
    b[2 * axis] = box.max[axis];
    a.row(2 * axis + 1) = -Eigen::RowVector3d::Unit(axis);
    b[2 * axis + 1] = -box.min[axis];
  }
  return {a, b};
}

ConvexPolytope ConvexPolytope::from_vertices(const std::vector<Eigen::Vector3d>& vertices) {
  // The faces of the hull are the planes through three of the points with every point on
  // one side: O(v³) candidate planes, each rejected as soon as points are seen on both
  // sides (on average after a few points), so about O(v³) in all and O(v⁴) at worst.
  // Everything is computed about the points' centroid, so that a hull far from the origin
  // (1e7 m, Earth-centred coordinates) is found to the same relative tolerance as one at it.
  for (const auto& p : vertices)
    if (!p.allFinite()) throw std::invalid_argument("a vertex is not finite");
  if (vertices.empty()) throw std::invalid_argument("the vertices span no volume");
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : vertices) centroid += p;
  centroid /= static_cast<double>(vertices.size());
  std::vector<Eigen::Vector3d> local;
  local.reserve(vertices.size());
  double extent = 0.0;
  for (const auto& p : vertices) {
    local.push_back(p - centroid);
    extent = std::max(extent, local.back().norm());
  }
  const double tolerance = 1e-9 * std::max(extent, 1e-300);
  const auto side = [&](const Eigen::Vector3d& n, const Eigen::Vector3d& origin) {
    // +1: every point on or below the plane; -1: on or above; 0: on both sides.
    bool above = false, below = false;
    for (const auto& p : local) {
      const double s = n.dot(p - origin);
      above = above || s > tolerance;
      below = below || s < -tolerance;
      if (above && below) return 0;
    }
    return above ? -1 : 1;
  };
  const int v = static_cast<int>(local.size());
  std::vector<Eigen::RowVector3d> normals;
  std::vector<double> offsets;
  for (int i = 0; i < v; ++i)
    for (int j = i + 1; j < v; ++j)
      for (int k = j + 1; k < v; ++k) {
        Eigen::Vector3d n = (local[j] - local[i]).cross(local[k] - local[i]);
        if (n.norm() <= tolerance * extent) continue;  // collinear
        n.normalize();
        const int outward = side(n, local[i]);
        if (outward == 0) continue;  // points on both sides: not a face
        n *= outward;
        const bool known = std::any_of(normals.begin(), normals.end(), [&](const Eigen::RowVector3d& m) {
          return (m - n.transpose()).norm() < 1e-9;
        });
        if (!known) {
          normals.push_back(n.transpose());
          offsets.push_back(n.dot(local[i]));
        }
      }
  if (normals.size() < 4) throw std::invalid_argument("the vertices span no volume");
  ConvexPolytope polytope;
  polytope.normals.resize(static_cast<Eigen::Index>(normals.size()), 3);
  polytope.offsets.resize(static_cast<Eigen::Index>(normals.size()));
  for (size_t f = 0; f < normals.size(); ++f) {
    polytope.normals.row(f) = normals[f];
    polytope.offsets[f] = offsets[f];
  }
  // Every vertex lies within the faces found (anything else is a defect here).
  for (const auto& p : local)
    if (polytope.signed_face_distance(p) > tolerance) throw std::logic_error("convex hull missed a vertex");
  return polytope.translated(centroid);
}

double ConvexPolytope::signed_face_distance(const Eigen::Vector3d& point) const {
  double worst = -std::numeric_limits<double>::infinity();
  for (int f = 0; f < faces(); ++f) worst = std::max(worst, normals.row(f).dot(point) - offsets[f]);
  return worst;
}

ConvexPolytope ConvexPolytope::inflated(const Eigen::Vector3d& vehicle_size, double margin) const {
  ConvexPolytope grown = *this;
  for (int f = 0; f < faces(); ++f)
    grown.offsets[f] +=
        0.5 * normals.row(f).cwiseAbs().dot(vehicle_size.transpose()) + margin * normals.row(f).norm();
  return grown;
}

ConvexPolytope ConvexPolytope::translated(const Eigen::Vector3d& offset) const {
  ConvexPolytope moved = *this;
  moved.offsets += normals * offset;
  return moved;
}

}  // namespace snapplan::geometry
