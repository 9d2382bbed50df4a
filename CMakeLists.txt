cmake_minimum_required(VERSION 3.25)
# C is enabled for the C99 code that Cyclone DDS's idlc generates (docs/dependencies.md).
project(snapplan VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SNAPPLAN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SNAPPLAN_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(SNAPPLAN_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
# What to build beyond the planning libraries (docs/packaging.md). The planner alone needs
# Eigen, SuiteSparse, FCL and nlohmann-json.
option(SNAPPLAN_WITH_SERVICE "The DDS service: snapplan-server, snapplan::client, snapplan call, snapplan-bench (Cyclone DDS)" ON)
option(SNAPPLAN_WITH_IPOPT "Ipopt as the second QP backend (--solver ipopt; auto above 1200 variables)" ON)
option(SNAPPLAN_WITH_NLOPT "NLopt's SLSQP as a segment-time method (time.method \"nlopt\")" ON)
option(SNAPPLAN_BUILD_TOOLS "The command-line programs snapplan and snapplan-bench (CLI11)" ON)
option(SNAPPLAN_WITH_PYTHON "The Python module snapplan (pybind11, NumPy)" ON)
if(SNAPPLAN_BUILD_TESTS AND NOT (SNAPPLAN_WITH_SERVICE AND SNAPPLAN_WITH_IPOPT AND SNAPPLAN_WITH_NLOPT
                                 AND SNAPPLAN_BUILD_TOOLS AND SNAPPLAN_WITH_PYTHON))
  message(FATAL_ERROR "the tests cover every part: set SNAPPLAN_BUILD_TESTS=OFF for a partial build")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(SnapplanTargets)
# Static libraries that a Python module (a shared object) links.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(SuiteSparseLdl REQUIRED)
find_package(Threads REQUIRED)
if(SNAPPLAN_BUILD_TOOLS)
  find_package(CLI11 REQUIRED)
endif()

add_subdirectory(solvers)
add_subdirectory(geometry)
add_subdirectory(planner)
if(SNAPPLAN_WITH_SERVICE)
  add_subdirectory(idl)
  add_subdirectory(server)
endif()
add_subdirectory(client)
if(SNAPPLAN_WITH_PYTHON)
  add_subdirectory(python)
endif()
# The benchmark runner is one of the product's three uses (docs/benchmarks.md); the Google
# Benchmark micro-benchmarks below are for developers.
if(SNAPPLAN_WITH_SERVICE AND SNAPPLAN_BUILD_TOOLS)
  add_subdirectory(benchmarks/runner)
endif()
include(SnapplanPackage)

if(SNAPPLAN_BUILD_TESTS OR SNAPPLAN_BUILD_BENCHMARKS)
  add_subdirectory(tests/support)
endif()
if(SNAPPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SNAPPLAN_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
