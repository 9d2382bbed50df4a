# The planning benchmark runner (docs/benchmarks.md): the library that loads suites, runs
# their cases in child processes and reports, and the snapplan-bench command.
snapplan_add_library(snapplan_bench_runner
  SOURCES
    src/suite.cpp
    src/scaling.cpp
    src/measurement.cpp
    src/record_json.cpp
    src/report.cpp
  PUBLIC_DEPENDS snapplan_planner snapplan_client
  PRIVATE_DEPENDS nlohmann_json::nlohmann_json)
target_compile_definitions(snapplan_bench_runner PRIVATE SNAPPLAN_SUITES_DIR="${PROJECT_SOURCE_DIR}/benchmarks/suites")

add_executable(snapplan-bench snapplan_bench.cpp)
target_link_libraries(snapplan-bench PRIVATE snapplan_bench_runner CLI11::CLI11)
snapplan_set_warnings(snapplan-bench)
target_compile_definitions(snapplan-bench PRIVATE SNAPPLAN_VERSION="${PROJECT_VERSION}")
