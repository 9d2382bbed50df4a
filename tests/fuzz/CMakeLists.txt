# Fuzz targets (docs/fuzzing.md): built by the `fuzz` preset with clang, libFuzzer and the
# address and undefined-behaviour sanitizers (SNAPPLAN_FUZZ=ON); run briefly by the CTest
# tests fuzz.* of the release build (tests/CMakeLists.txt) and at length by scripts/fuzz.sh.
add_library(snapplan_fuzz_support STATIC cdr_bytes.cpp round_trips.cpp)
target_link_libraries(snapplan_fuzz_support PUBLIC snapplan_messages)
snapplan_set_warnings(snapplan_fuzz_support)

foreach(target fuzz_problem_file fuzz_plan_file fuzz_plan_request)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE snapplan_fuzz_support snapplan_io snapplan_service_policy)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  snapplan_set_warnings(${target})
endforeach()

# Seeds of the request target, made from the repository's problem files.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE snapplan_fuzz_support snapplan_io)
snapplan_set_warnings(fuzz_seeds)
file(GLOB seed_problems ${PROJECT_SOURCE_DIR}/examples/*.json ${PROJECT_SOURCE_DIR}/tests/support/problems/*.json)
set(seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
add_custom_command(OUTPUT ${seeds}/made
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${seeds}
  COMMAND fuzz_seeds ${seeds}/fuzz_plan_request ${seed_problems}
  COMMAND ${CMAKE_COMMAND} -E touch ${seeds}/made
  DEPENDS fuzz_seeds ${seed_problems}
  COMMENT "Seeds of the fuzz targets from examples/ and tests/support/problems/")
# The JSON targets' dictionary: every property name of the two file schemas.
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/json.dict
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/make_dictionary.py ${CMAKE_CURRENT_BINARY_DIR}/json.dict
          ${PROJECT_SOURCE_DIR}/schema/snapplan.problem-1.schema.json ${PROJECT_SOURCE_DIR}/schema/snapplan.plan-1.schema.json
  DEPENDS make_dictionary.py ${PROJECT_SOURCE_DIR}/schema/snapplan.problem-1.schema.json
          ${PROJECT_SOURCE_DIR}/schema/snapplan.plan-1.schema.json)
add_custom_target(snapplan_fuzzers ALL
  DEPENDS fuzz_problem_file fuzz_plan_file fuzz_plan_request ${seeds}/made ${CMAKE_CURRENT_BINARY_DIR}/json.dict)
