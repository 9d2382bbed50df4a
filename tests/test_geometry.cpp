#include "snapplan/geometry/box.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace snapplan::geometry
