# What tests (and benchmarks) share: test problems and scenes (scenarios.h, test_problems.h,
# qp_examples.h, the problem files here) and independent references (reference_min_snap,
# reference_obstacles).
add_library(snapplan_test_support STATIC reference_min_snap.cpp reference_obstacles.cpp)
target_include_directories(snapplan_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(snapplan_test_support PUBLIC snapplan_planner)
snapplan_set_warnings(snapplan_test_support)
