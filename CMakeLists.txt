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

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SnapplanTargets)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SuiteSparseLdl REQUIRED)
find_package(NLopt 2.7 REQUIRED CONFIG)
find_package(Threads REQUIRED)

add_subdirectory(solvers)
add_subdirectory(geometry)
add_subdirectory(planner)
add_subdirectory(idl)
add_subdirectory(server)
add_subdirectory(client)
# The benchmark runner is one of the product's three uses (docs/benchmarks.md); the Google
# Benchmark micro-benchmarks below are for developers.
add_subdirectory(benchmarks/runner)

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
