snapplan_add_library(snapplan_solvers
  SOURCES src/equality_qp.cpp src/dual_active_set_qp.cpp
  PUBLIC_DEPENDS Eigen3::Eigen
  PRIVATE_DEPENDS SuiteSparse::ldl)
