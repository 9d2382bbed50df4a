find_package(benchmark REQUIRED)

# snapplan_add_benchmark(name source...) — a Google Benchmark executable.
function(snapplan_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE snapplan_test_support benchmark::benchmark)
  snapplan_set_warnings(${name})
endfunction()

snapplan_add_benchmark(bench_keyframe_solve bench_keyframe_solve.cpp)
snapplan_add_benchmark(bench_fixed_terminal_time bench_fixed_terminal_time.cpp)
snapplan_add_benchmark(bench_qp bench_qp.cpp)
snapplan_add_benchmark(bench_segment_times bench_segment_times.cpp)
snapplan_add_benchmark(bench_flatness bench_flatness.cpp)
snapplan_add_benchmark(bench_obstacles bench_obstacles.cpp)
snapplan_add_benchmark(bench_continuous bench_continuous.cpp)
target_link_libraries(bench_continuous PRIVATE snapplan_bench_runner)
target_compile_definitions(bench_continuous PRIVATE SNAPPLAN_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/tests/support/problems"
                                                   SNAPPLAN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
snapplan_add_benchmark(bench_team bench_team.cpp)
snapplan_add_benchmark(bench_time_allocation bench_time_allocation.cpp)
target_link_libraries(bench_team PRIVATE snapplan_bench_runner)
# The service end to end against a bare DDS echo (a plain program, not Google Benchmark: it
# drives a real server process).
# It and stress_service (the service under stress: SIGKILL, restarts, malformed requests)
# drive real server processes (server_process.h).
foreach(program bench_service stress_service)
  add_executable(${program} ${program}.cpp server_process.cpp)
  target_link_libraries(${program} PRIVATE snapplan_client snapplan_planner Threads::Threads)
  snapplan_set_warnings(${program})
  target_compile_definitions(${program} PRIVATE SNAPPLAN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                                SNAPPLAN_SERVER_PATH="$<TARGET_FILE:snapplan-server>")
  add_dependencies(${program} snapplan-server)
endforeach()

# The smallest case of every benchmark also runs as a test, so benchmarks never rot.
add_test(NAME benchmark.keyframe_solve.smallest
         COMMAND bench_keyframe_solve --benchmark_filter=/2$ --benchmark_min_time=0.001)
add_test(NAME benchmark.fixed_terminal_time.smallest
         COMMAND bench_fixed_terminal_time --benchmark_min_time=0.001)
add_test(NAME benchmark.qp.smallest
         COMMAND bench_qp --benchmark_filter=ActiveSet/5$|Ipopt/5$ --benchmark_min_time=0.001)
add_test(NAME benchmark.segment_times.smallest
         COMMAND bench_segment_times --benchmark_filter=/5$|/10$ --benchmark_min_time=0.001)
add_test(NAME benchmark.flatness.smallest COMMAND bench_flatness --benchmark_filter=Only|AndFlatness|/2$ --benchmark_min_time=0.001)
add_test(NAME benchmark.continuous.smallest COMMAND bench_continuous --benchmark_filter=/0$ --benchmark_min_time=0.001)
add_test(NAME benchmark.team.smallest COMMAND bench_team --benchmark_filter=PerInterval/3$|RandomSwaps/2$ --benchmark_min_time=0.001)
add_test(NAME benchmark.obstacles.smallest COMMAND bench_obstacles --benchmark_filter=/24$ --benchmark_min_time=0.001)
add_test(NAME benchmark.service.smallest COMMAND bench_service 5)
add_test(NAME benchmark.stress_service.smallest COMMAND stress_service 60 4)
# Real server processes on domains 200–231: never beside the other tests of real DDS
# processes (tests/CMakeLists.txt), whose domains they could share.
set_tests_properties(benchmark.service.smallest benchmark.stress_service.smallest PROPERTIES RESOURCE_LOCK machine_load)
add_test(NAME benchmark.time_allocation.smallest COMMAND bench_time_allocation --benchmark_filter=/10$ --benchmark_min_time=0.001)
