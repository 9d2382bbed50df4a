# Problem-agnostic numerics. Ipopt (a second QP backend) and NLopt (SLSQP, a segment-time
# method) are alternatives: without them their entry points report that this build lacks
# them (build_config.h says which a build has).
set(sources src/equality_qp.cpp src/block_tridiagonal.cpp src/dual_active_set_qp.cpp src/sparse_dual_active_set_qp.cpp src/branch_and_bound.cpp src/sparse_qp.cpp)
set(private_depends SuiteSparse::ldl)
if(SNAPPLAN_WITH_IPOPT)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
  list(APPEND sources src/ipopt_qp.cpp)
  list(APPEND private_depends PkgConfig::IPOPT)
else()
  list(APPEND sources src/ipopt_qp_absent.cpp)
endif()
if(SNAPPLAN_WITH_NLOPT)
  find_package(NLopt 2.7 REQUIRED CONFIG)
  list(APPEND sources src/slsqp.cpp)
  list(APPEND private_depends NLopt::nlopt)
else()
  list(APPEND sources src/slsqp_absent.cpp)
endif()

snapplan_add_library(snapplan_solvers
  SOURCES ${sources}
  PUBLIC_DEPENDS Eigen3::Eigen
  PRIVATE_DEPENDS ${private_depends})
if(SNAPPLAN_WITH_IPOPT)
  set(SNAPPLAN_HAVE_IPOPT true)
else()
  set(SNAPPLAN_HAVE_IPOPT false)
endif()
if(SNAPPLAN_WITH_NLOPT)
  set(SNAPPLAN_HAVE_NLOPT true)
else()
  set(SNAPPLAN_HAVE_NLOPT false)
endif()
configure_file(build_config.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/snapplan/solvers/build_config.h @ONLY)
target_include_directories(snapplan_solvers PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/snapplan/solvers/build_config.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/snapplan/solvers)
