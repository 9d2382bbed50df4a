// FCL clearance queries (geometry/clearance.h) against analytic distances, and the shapes
// they refuse.
#include "snapplan/geometry/box.h"
#include "snapplan/geometry/clearance.h"
#include "snapplan/geometry/convex_polytope.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace snapplan::geometry {
namespace {

// FCL's clearance of the vehicle box from box obstacles equals the analytic distance between
// axis-aligned boxes, ‖(max(0, gap_x), max(0, gap_y), max(0, gap_z))‖, to 1e-9 on 2000
// random placements (separated ones at least 1 mm apart; FCL's GJK converges to ~1e-10);
// overlapping placements are collisions. A box given as a general convex polytope (a
// rotated copy would not be a box) gives the same answers through FCL's convex shape.
TEST(Clearance, FclAgreesWithTheAnalyticBoxDistance) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> coordinate(-2.0, 2.0), length(0.1, 1.5);
  const Eigen::Vector3d vehicle(0.55, 0.55, 0.1);
  int separated = 0, colliding = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3d centre(coordinate(rng), coordinate(rng), coordinate(rng));
    const Eigen::Vector3d half(0.5 * length(rng), 0.5 * length(rng), 0.5 * length(rng));
    const AxisAlignedBox box{centre - half, centre + half};
    // The same box as a polytope FCL must treat as a convex hull: one face split in two
    // coplanar halves is not a box to box_geometry, but is the same set.
    ConvexPolytope as_hull = ConvexPolytope::from_box(box);
    as_hull.normals.conservativeResize(7, Eigen::NoChange);
    as_hull.offsets.conservativeResize(7);
    as_hull.normals.row(6) = as_hull.normals.row(0);
    as_hull.offsets[6] = as_hull.offsets[0];
    const ClearanceQuery query(VehicleShape::kBox, vehicle, {ConvexPolytope::from_box(box)});
    const Eigen::Vector3d p(coordinate(rng), coordinate(rng), coordinate(rng));
    Eigen::Vector3d gap;
    for (int a = 0; a < 3; ++a)
      gap[a] = std::max({0.0, box.min[a] - (p[a] + vehicle[a] / 2), (p[a] - vehicle[a] / 2) - box.max[a]});
    const double analytic = gap.norm();
    const bool overlap = ((p - centre).cwiseAbs().array() < (half + vehicle / 2).array()).all();
    const ClearanceQuery::Answer answer = query.query(0, p, Eigen::Vector3d::Zero());
    EXPECT_NEAR(query.bounding_distance(0, p, Eigen::Vector3d::Zero()), analytic,
                1e-12);  // boxes: the bound is exact
    if (overlap) {
      EXPECT_TRUE(answer.collides) << trial;
      ++colliding;
      continue;
    }
    if (analytic < 1e-3) continue;  // touching: either answer is right
    ++separated;
    EXPECT_FALSE(answer.collides) << trial;
    EXPECT_NEAR(answer.distance, analytic, 1e-9) << trial;
    if (trial % 10 == 0) {  // the convex-hull path, on a tenth of the cases
      const ClearanceQuery hull(VehicleShape::kBox, vehicle, {as_hull});
      EXPECT_NEAR(hull.query(0, p, Eigen::Vector3d::Zero()).distance, analytic, 1e-6) << trial;
    }
  }
  EXPECT_GT(separated, 500);
  EXPECT_GT(colliding, 20);
}

// An unbounded polytope (a half-space) has no vertices and is refused by the clearance check.
TEST(Clearance, UnboundedObstaclesAreRefused) {
  const ConvexPolytope floor =
      ConvexPolytope::from_half_spaces(Eigen::RowVector3d(0, 0, 1), Eigen::VectorXd::Zero(1));
  EXPECT_TRUE(polytope_vertices(floor).empty());
  EXPECT_EQ(polytope_vertices(ConvexPolytope::from_box({{0, 0, 0}, {1, 1, 1}})).size(), 8u);
  // The unit box without its top face and with its bottom edge at x = 0 chamfered (x + z ≥
  // 0.5): its normals span space and its six vertices span a volume, but it recedes along
  // +z (found on the ray through the two y faces); and a box of no height has vertices only
  // in one plane. Neither is a bounded polytope with volume.
  Eigen::Matrix<double, Eigen::Dynamic, 3> open_normals(6, 3);
  open_normals << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, -1, -1, 0, -1;
  Eigen::VectorXd open_offsets(6);
  open_offsets << 1, 0, 1, 0, 0, -0.5;
  const ConvexPolytope open_box = ConvexPolytope::from_half_spaces(open_normals, open_offsets);
  EXPECT_TRUE(polytope_vertices(open_box).empty());
  EXPECT_TRUE(polytope_vertices(ConvexPolytope::from_box({{0, 0, 0}, {1, 1, 0}})).empty());
  EXPECT_THROW(ClearanceQuery(VehicleShape::kBox, {0.5, 0.5, 0.1}, {floor}), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::geometry
