find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

snapplan_add_library(snapplan_solvers
  SOURCES src/equality_qp.cpp src/dual_active_set_qp.cpp src/branch_and_bound.cpp src/ipopt_qp.cpp src/slsqp.cpp
  PUBLIC_DEPENDS Eigen3::Eigen
  PRIVATE_DEPENDS SuiteSparse::ldl PkgConfig::IPOPT NLopt::nlopt)
