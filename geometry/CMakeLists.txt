# Shapes (boxes, convex polytopes) that corridors and obstacles build on.
snapplan_add_library(snapplan_geometry
  SOURCES src/convex_polytope.cpp
  PUBLIC_DEPENDS Eigen3::Eigen)
