# The planning benchmark runner (docs/benchmarks.md): the library that loads suites, runs
# their cases in child processes and reports, and the snapplan-bench command.
snapplan_add_library(snapplan_bench_runner INTERNAL
  SOURCES
    src/suite.cpp
    src/scaling.cpp
    src/measurement.cpp
    src/record_json.cpp
    src/report.cpp
  PUBLIC_DEPENDS snapplan_planner snapplan_client
  PRIVATE_DEPENDS nlohmann_json::nlohmann_json)
target_compile_definitions(snapplan_bench_runner PRIVATE SNAPPLAN_SUITES_DIR="${PROJECT_SOURCE_DIR}/benchmarks/suites")

snapplan_add_program(snapplan-bench SOURCES snapplan_bench.cpp LIBRARIES snapplan_bench_runner CLI11::CLI11)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/benchmarks/suites/ DESTINATION ${CMAKE_INSTALL_DATADIR}/snapplan/suites)
