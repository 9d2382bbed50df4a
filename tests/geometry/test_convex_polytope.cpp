#include "snapplan/geometry/box.h"
#include "snapplan/geometry/convex_polytope.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace snapplan::geometry {
namespace {

TEST(AxisAlignedBox, InflationByVehicleSizeAndMargin) {
  const AxisAlignedBox box{{0, 0, 0}, {1, 2, 3}};
  ASSERT_TRUE(box.valid());
  const AxisAlignedBox grown = box.inflated({0.2, 0.4, 0.6}, 0.05);
  EXPECT_TRUE(grown.min.isApprox(Eigen::Vector3d(-0.15, -0.25, -0.35)));
  EXPECT_TRUE(grown.max.isApprox(Eigen::Vector3d(1.15, 2.25, 3.35)));
  // A vehicle centre just outside the inflated box keeps its body out of the box.
  EXPECT_FALSE(grown.contains({1.151, 1.0, 1.0}));
  EXPECT_TRUE(grown.contains({1.149, 1.0, 1.0}));
  EXPECT_FALSE((AxisAlignedBox{{1, 0, 0}, {0, 1, 1}}).valid());
}

// A box as a polytope, and the hull of its 8 corners (plus interior points, which must not
// become faces), contain exactly the points the box contains (10⁴ random points); inflating
// the box polytope equals inflating the box; translating moves every face.
TEST(ConvexPolytope, BoxHullInflationAndTranslationAgreeWithTheBox) {
  const AxisAlignedBox box{{-1, 0, 2}, {1, 0.5, 3}};
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i)
    corners.emplace_back(i & 1 ? box.max.x() : box.min.x(), i & 2 ? box.max.y() : box.min.y(),
                         i & 4 ? box.max.z() : box.min.z());
  corners.push_back(0.5 * (box.min + box.max));
  const ConvexPolytope hull = ConvexPolytope::from_vertices(corners);
  EXPECT_EQ(hull.faces(), 6);
  const ConvexPolytope as_box = ConvexPolytope::from_box(box);
  const ConvexPolytope grown = as_box.inflated({0.2, 0.4, 0.6}, 0.05);
  const AxisAlignedBox grown_box = box.inflated({0.2, 0.4, 0.6}, 0.05);
  const ConvexPolytope moved = as_box.translated({0.3, -1, 0});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coordinate(-2.0, 4.0);
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3d p(coordinate(rng), coordinate(rng), coordinate(rng));
    EXPECT_EQ(hull.contains(p, 1e-12), box.contains(p));
    EXPECT_EQ(as_box.contains(p), box.contains(p));
    EXPECT_EQ(grown.contains(p, 1e-12), grown_box.contains(p));
    EXPECT_EQ(moved.contains(p + Eigen::Vector3d(0.3, -1, 0), 1e-12), box.contains(p));
  }
  EXPECT_NEAR(as_box.signed_face_distance({1.5, 0.25, 2.5}), 0.5, 1e-15);
}

// A tetrahedron from its vertices: 4 faces, each vertex on exactly three of them. Flat
// points and zero normals are rejected.
// Faces are scaled to unit normals once: a polytope made from its own faces has the same
// numbers, bit for bit (a problem or request written from it reads back unchanged), over
// 1000 random faces whose division by the norm leaves a norm off 1 in the last bits.
TEST(ConvexPolytope, FacesOfUnitNormalReadBackUnchanged) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-3.0, 3.0);
  Eigen::Matrix<double, Eigen::Dynamic, 3> a(1000, 3);
  Eigen::VectorXd b(1000);
  for (int f = 0; f < 1000; ++f) {
    a.row(f) << uniform(random), uniform(random), uniform(random);
    b[f] = uniform(random);
  }
  const ConvexPolytope once = ConvexPolytope::from_half_spaces(a, b);
  const ConvexPolytope twice = ConvexPolytope::from_half_spaces(once.normals, once.offsets);
  EXPECT_TRUE((twice.normals.array() == once.normals.array()).all());
  EXPECT_TRUE((twice.offsets.array() == once.offsets.array()).all());
  EXPECT_NEAR((once.normals.rowwise().norm().array() - 1.0).abs().maxCoeff(), 0.0, 1e-15);
  // Scaled faces are still scaled to unit length (the same plane, the same side).
  const ConvexPolytope doubled = ConvexPolytope::from_half_spaces(2.0 * once.normals, 2.0 * once.offsets);
  EXPECT_LT((doubled.normals - once.normals).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(ConvexPolytope, HullOfATetrahedronAndBadInput) {
  const std::vector<Eigen::Vector3d> tetrahedron = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const ConvexPolytope hull = ConvexPolytope::from_vertices(tetrahedron);
  ASSERT_EQ(hull.faces(), 4);
  for (const Eigen::Vector3d& v : tetrahedron) {
    int on = 0;
    for (int f = 0; f < 4; ++f) on += std::abs(hull.normals.row(f).dot(v) - hull.offsets[f]) < 1e-12;
    EXPECT_EQ(on, 3);
  }
  EXPECT_TRUE(hull.contains({0.2, 0.2, 0.2}));
  EXPECT_FALSE(hull.contains({0.5, 0.5, 0.5}));
  EXPECT_THROW(ConvexPolytope::from_vertices({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}),
               std::invalid_argument);
  EXPECT_THROW(
      ConvexPolytope::from_half_spaces(Eigen::Matrix<double, 1, 3>::Zero(), Eigen::VectorXd::Ones(1)),
      std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::geometry
