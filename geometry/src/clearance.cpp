#include "snapplan/geometry/clearance.h"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace snapplan::geometry {

std::string_view to_string(VehicleShape shape) {
  return shape == VehicleShape::kCylinder ? "cylinder" : "box";
}

namespace {

// Whether the polytope {p : N p ≤ b} with vertices is unbounded: then its recession cone
// {d : N d ≤ 0} is a pointed cone other than {0}, whose extreme rays each lie on two face
// planes through the origin, d = ±(n_i × n_j). O(f²) candidate rays, each rejected at the
// first face it leaves.
bool has_recession_direction(const Eigen::Matrix<double, Eigen::Dynamic, 3>& normals) {
  const int f = static_cast<int>(normals.rows());
  for (int i = 0; i < f; ++i)
    for (int j = i + 1; j < f; ++j) {
      const Eigen::Vector3d d = normals.row(i).cross(normals.row(j)).transpose();
      if (d.norm() < 1e-9) continue;  // parallel faces
      for (const double sign : {1.0, -1.0}) {
        bool leaves = false;
        for (int k = 0; k < f && !leaves; ++k) leaves = sign * normals.row(k).dot(d) > 1e-9 * d.norm();
        if (!leaves) return true;
      }
    }
  return false;
}

// Whether the points span a volume (not all on one plane), to `tolerance`.
bool span_volume(const std::vector<Eigen::Vector3d>& points, double tolerance) {
  const Eigen::Vector3d& o = points.front();
  auto farthest = [&](auto distance) {
    return *std::max_element(
        points.begin(), points.end(),
        [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return distance(a) < distance(b); });
  };
  const Eigen::Vector3d a = farthest([&](const Eigen::Vector3d& p) { return (p - o).norm(); });
  if ((a - o).norm() <= tolerance) return false;
  const Eigen::Vector3d u = (a - o).normalized();
  const Eigen::Vector3d b = farthest([&](const Eigen::Vector3d& p) { return (p - o).cross(u).norm(); });
  const Eigen::Vector3d n = (b - o).cross(u);
  if (n.norm() <= tolerance) return false;
  const Eigen::Vector3d c =
      farthest([&](const Eigen::Vector3d& p) { return std::abs((p - o).dot(n.normalized())); });
  return std::abs((c - o).dot(n.normalized())) > tolerance;
}

}  // namespace

std::vector<Eigen::Vector3d> polytope_vertices(const ConvexPolytope& polytope) {
  const int f = polytope.faces();
  // Normals that do not span space leave a line or plane of recession: unbounded.
  const Eigen::Matrix3d gram = polytope.normals.transpose() * polytope.normals;
  if (f < 4 || std::abs(gram.determinant()) < 1e-12) return {};
  // About a local origin, the least-squares point of the face planes, so that tolerances
  // are relative to the polytope's size, not to its distance from the origin (1e7 m away,
  // an absolute 1e-9 of the offsets let spurious vertices through).
  const Eigen::Vector3d centre = gram.ldlt().solve(polytope.normals.transpose() * polytope.offsets);
  const Eigen::VectorXd offsets = polytope.offsets - polytope.normals * centre;
  // Rounding in the faces grows with the distance from the origin (1e-16 of it, times the
  // conditioning of three faces): vertices within 1e-13 of it are one.
  const double tolerance = 1e-9 * std::max(offsets.cwiseAbs().maxCoeff(), 1e-300) + 1e-13 * centre.norm();
  std::vector<Eigen::Vector3d> vertices;
  for (int i = 0; i < f; ++i)
    for (int j = i + 1; j < f; ++j) {
      const Eigen::Vector3d ni = polytope.normals.row(i).transpose(),
                            nj = polytope.normals.row(j).transpose();
      const Eigen::Vector3d ij = ni.cross(nj);
      for (int k = j + 1; k < f; ++k) {
        // Cramer's rule for the point on the three planes: p = Σ b_i (n_j × n_k) / det.
        const Eigen::Vector3d nk = polytope.normals.row(k).transpose();
        const double det = ij.dot(nk);
        if (std::abs(det) < 1e-12) continue;
        const Eigen::Vector3d p =
            (offsets[i] * nj.cross(nk) + offsets[j] * nk.cross(ni) + offsets[k] * ij) / det;
        // Outside some face: not a vertex (stops at the first such face, so a candidate
        // costs a few faces on average, and the enumeration about O(f³)).
        bool outside = false;
        for (int g = 0; g < f && !outside; ++g)
          outside = polytope.normals.row(g).dot(p) - offsets[g] > tolerance;
        if (outside) continue;
        if (std::none_of(vertices.begin(), vertices.end(),
                         [&](const Eigen::Vector3d& q) { return (q - p).norm() < tolerance; }))
          vertices.push_back(p);
      }
    }
  if (vertices.size() < 4 || !span_volume(vertices, tolerance) || has_recession_direction(polytope.normals))
    return {};
  for (Eigen::Vector3d& v : vertices) v += centre;
  return vertices;
}

namespace {

// An FCL convex shape: the vertices, and each face's vertices ordered counter-clockwise as
// seen from outside.
std::shared_ptr<fcl::CollisionGeometryd> convex_geometry(const ConvexPolytope& polytope) {
  const std::vector<Eigen::Vector3d> points = polytope_vertices(polytope);
  if (points.empty())
    throw std::invalid_argument("an obstacle for the clearance check must be a bounded polytope");
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(points.begin(), points.end());
  auto faces = std::make_shared<std::vector<int>>();
  int count = 0;
  for (int f = 0; f < polytope.faces(); ++f) {
    const Eigen::Vector3d n = polytope.normals.row(f).transpose();
    std::vector<int> on;
    for (int v = 0; v < static_cast<int>(points.size()); ++v)
      if (std::abs(n.dot(points[v]) - polytope.offsets[f]) < 1e-9 * (1 + std::abs(polytope.offsets[f])))
        on.push_back(v);
    if (on.size() < 3) continue;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int v : on) centre += points[v];
    centre /= static_cast<double>(on.size());
    const Eigen::Vector3d u = (points[on[0]] - centre).normalized(), w = n.cross(u);
    std::sort(on.begin(), on.end(), [&](int a, int b) {
      return std::atan2((points[a] - centre).dot(w), (points[a] - centre).dot(u)) <
             std::atan2((points[b] - centre).dot(w), (points[b] - centre).dot(u));
    });
    faces->push_back(static_cast<int>(on.size()));
    faces->insert(faces->end(), on.begin(), on.end());
    ++count;
  }
  return std::make_shared<fcl::Convexd>(vertices, count, faces);
}

// A box obstacle (six axis-aligned faces) as an FCL box and its centre; nullptr otherwise.
std::shared_ptr<fcl::CollisionGeometryd> box_geometry(const ConvexPolytope& polytope,
                                                      Eigen::Vector3d& centre) {
  if (polytope.faces() != 6) return nullptr;
  Eigen::Vector3d low = Eigen::Vector3d::Constant(NAN), high = Eigen::Vector3d::Constant(NAN);
  for (int f = 0; f < 6; ++f) {
    const Eigen::Vector3d n = polytope.normals.row(f).transpose();
    int axis;
    if (std::abs(std::abs(n.maxCoeff(&axis)) - 1.0) > 1e-12 &&
        std::abs(std::abs(n.minCoeff(&axis)) - 1.0) > 1e-12)
      return nullptr;
    if (std::abs(n.norm() - std::abs(n[axis])) > 1e-12) return nullptr;
    if (n[axis] > 0)
      high[axis] = polytope.offsets[f];
    else
      low[axis] = -polytope.offsets[f];
  }
  if (!low.allFinite() || !high.allFinite() || !((high - low).array() > 0).all()) return nullptr;
  centre = 0.5 * (low + high);
  const Eigen::Vector3d size = high - low;
  return std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
}

}  // namespace

struct ClearanceQuery::Shapes {
  std::shared_ptr<fcl::CollisionGeometryd> vehicle;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> obstacles;
  std::vector<Eigen::Vector3d> origins;    // where each obstacle geometry is centred
  Eigen::Vector3d vehicle_half;            // half-extents of the vehicle's bounding box
  std::vector<Eigen::Vector3d> low, high;  // each obstacle's bounding box, untranslated
};

ClearanceQuery::ClearanceQuery(VehicleShape shape, const Eigen::Vector3d& size,
                               const std::vector<ConvexPolytope>& obstacles)
    : shapes_(std::make_unique<Shapes>()) {
  if (!((size.array() > 0).all()) || !size.allFinite())
    throw std::invalid_argument("the vehicle size must be positive");
  if (shape == VehicleShape::kBox)
    shapes_->vehicle = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
  else
    shapes_->vehicle = std::make_shared<fcl::Cylinderd>(0.5 * std::max(size.x(), size.y()), size.z());
  shapes_->vehicle_half = shape == VehicleShape::kBox
                              ? Eigen::Vector3d(0.5 * size)
                              : Eigen::Vector3d(0.5 * std::max(size.x(), size.y()),
                                                0.5 * std::max(size.x(), size.y()), 0.5 * size.z());
  for (const ConvexPolytope& obstacle : obstacles) {
    const std::vector<Eigen::Vector3d> corners = polytope_vertices(obstacle);
    if (corners.empty())
      throw std::invalid_argument("an obstacle for the clearance check must be a bounded polytope");
    Eigen::Vector3d low = corners.front(), high = corners.front();
    for (const Eigen::Vector3d& c : corners) low = low.cwiseMin(c), high = high.cwiseMax(c);
    shapes_->low.push_back(low);
    shapes_->high.push_back(high);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    auto geometry = box_geometry(obstacle, centre);
    if (!geometry) geometry = convex_geometry(obstacle);
    shapes_->obstacles.push_back(std::move(geometry));
    shapes_->origins.push_back(centre);
  }
}

ClearanceQuery::~ClearanceQuery() = default;
ClearanceQuery::ClearanceQuery(ClearanceQuery&&) noexcept = default;
ClearanceQuery& ClearanceQuery::operator=(ClearanceQuery&&) noexcept = default;

int ClearanceQuery::obstacles() const { return static_cast<int>(shapes_->obstacles.size()); }

double ClearanceQuery::bounding_distance(int obstacle, const Eigen::Vector3d& position,
                                         const Eigen::Vector3d& offset) const {
  const Eigen::Vector3d low = shapes_->low[obstacle] + offset, high = shapes_->high[obstacle] + offset;
  const Eigen::Vector3d gap = (low - (position + shapes_->vehicle_half))
                                  .cwiseMax((position - shapes_->vehicle_half) - high)
                                  .cwiseMax(Eigen::Vector3d::Zero());
  return gap.norm();
}

ClearanceQuery::Answer ClearanceQuery::query(int obstacle, const Eigen::Vector3d& position,
                                             const Eigen::Vector3d& offset) const {
  fcl::Transform3d vehicle_pose = fcl::Transform3d::Identity();
  vehicle_pose.translation() = position;
  fcl::Transform3d obstacle_pose = fcl::Transform3d::Identity();
  obstacle_pose.translation() = shapes_->origins[obstacle] + offset;
  const fcl::CollisionObjectd a(shapes_->vehicle, vehicle_pose),
      b(shapes_->obstacles[obstacle], obstacle_pose);
  fcl::CollisionRequestd collision_request;
  fcl::CollisionResultd collision_result;
  fcl::collide(&a, &b, collision_request, collision_result);
  if (collision_result.isCollision()) return {true, 0.0};
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_INDEP;
  fcl::DistanceResultd result;
  fcl::distance(&a, &b, request, result);
  return {false, result.min_distance};
}

}  // namespace snapplan::geometry
