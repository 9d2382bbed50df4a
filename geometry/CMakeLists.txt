# Shapes (boxes, convex polytopes) that corridors and obstacles build on, and the FCL
# clearance check of the real vehicle shape (FCL stays private to this library).
find_package(fcl 0.7 REQUIRED)
snapplan_add_library(snapplan_geometry
  SOURCES src/convex_polytope.cpp src/clearance.cpp
  PUBLIC_DEPENDS Eigen3::Eigen
  PRIVATE_DEPENDS fcl)
