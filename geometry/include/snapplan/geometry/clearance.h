#pragma once
// Clearance of the real vehicle shape from obstacles, by FCL (the verification of thesis
// §7.2.4: "after the trajectory is found we perform a collision check to ensure that the
// actual quadrotor shape does not intersect with any of the obstacles").
//
// The vehicle is a world-aligned box (l_x, l_y, l_z) — the thesis's prism, large enough for
// any attitude — or the tip-to-tip cylinder (diameter max(l_x, l_y), height l_z) about z_W.
// Obstacles are bounded convex polytopes (FCL boxes when they are boxes, FCL convex hulls
// otherwise), translated for moving obstacles.
//
// FCL use (docs/dependencies.md): collide() first; distance() only for separated pairs and with
// the GST_INDEP solver (the default GJK gives wrong box distances; signed distance on
// penetrating shapes aborts in Debian's build).
#include "snapplan/geometry/convex_polytope.h"

#include <Eigen/Dense>

#include <memory>
#include <string_view>
#include <vector>

namespace snapplan::geometry {

enum class VehicleShape { kBox, kCylinder };
std::string_view to_string(VehicleShape shape);  // "box", "cylinder"

class ClearanceQuery {
 public:
  // Throws std::invalid_argument for an unbounded obstacle or a non-positive size.
  ClearanceQuery(VehicleShape shape, const Eigen::Vector3d& size,
                 const std::vector<ConvexPolytope>& obstacles);
  ~ClearanceQuery();
  ClearanceQuery(ClearanceQuery&&) noexcept;
  ClearanceQuery& operator=(ClearanceQuery&&) noexcept;

  struct Answer {
    bool collides = false;
    double distance = 0.0;  // separation (m); 0 when colliding
  };
  // The vehicle centred at `position` against obstacle i translated by `offset`.
  Answer query(int obstacle, const Eigen::Vector3d& position, const Eigen::Vector3d& offset) const;
  // A lower bound on that distance, without FCL: the distance between the two shapes'
  // axis-aligned bounding boxes (0 when they overlap).
  double bounding_distance(int obstacle, const Eigen::Vector3d& position,
                           const Eigen::Vector3d& offset) const;
  int obstacles() const;

 private:
  struct Shapes;
  std::unique_ptr<Shapes> shapes_;
};

// The vertices of a bounded polytope (every intersection of three faces that lies in all
// faces; a candidate is dropped at the first face it is outside of: about O(f³), O(f⁴) at
// worst), or an empty vector when the polytope is unbounded or has no volume.
std::vector<Eigen::Vector3d> polytope_vertices(const ConvexPolytope& polytope);

}  // namespace snapplan::geometry
