find_package(benchmark REQUIRED)

# snapplan_add_benchmark(name source...) — a Google Benchmark executable.
function(snapplan_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE snapplan_planner benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  snapplan_set_warnings(${name})
endfunction()

snapplan_add_benchmark(bench_keyframe_solve bench_keyframe_solve.cpp)

# The smallest case of every benchmark also runs as a test, so benchmarks never rot.
add_test(NAME benchmark.keyframe_solve.smallest
         COMMAND bench_keyframe_solve --benchmark_filter=/2$ --benchmark_min_time=0.001)
