find_package(GTest REQUIRED)
include(GoogleTest)

# Where a test goes: tests/<folder>/test_<file>.cpp tests <folder>/…/<file>.{h,cpp} (e.g.
# tests/planner/model/test_validation.cpp tests planner/model/src/validation.cpp); a
# program's end-to-end tests are named after the program (tests/server/test_snapplan_server.cpp);
# problems, references and helpers that several tests share live in tests/support/.

# snapplan_add_test(name source...) — one GoogleTest executable, its cases registered in CTest.
function(snapplan_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE snapplan_test_support GTest::gtest_main)
  snapplan_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

snapplan_add_test(test_equality_qp solvers/test_equality_qp.cpp)
snapplan_add_test(test_block_tridiagonal solvers/test_block_tridiagonal.cpp)
snapplan_add_test(test_dual_active_set_qp solvers/test_dual_active_set_qp.cpp)
snapplan_add_test(test_sparse_dual_active_set_qp solvers/test_sparse_dual_active_set_qp.cpp)
snapplan_add_test(test_branch_and_bound solvers/test_branch_and_bound.cpp)
snapplan_add_test(test_ipopt_qp solvers/test_ipopt_qp.cpp)
snapplan_add_test(test_slsqp solvers/test_slsqp.cpp)
snapplan_add_test(test_convex_polytope geometry/test_convex_polytope.cpp)
snapplan_add_test(test_clearance geometry/test_clearance.cpp)
snapplan_add_test(test_legendre_basis planner/polynomial/test_legendre_basis.cpp)
snapplan_add_test(test_polynomial_scaling planner/polynomial/test_polynomial_scaling.cpp)
snapplan_add_test(test_bernstein planner/polynomial/test_bernstein.cpp)
snapplan_add_test(test_monomial planner/polynomial/test_monomial.cpp)
snapplan_add_test(test_plan planner/model/test_plan.cpp)
snapplan_add_test(test_validation planner/model/test_validation.cpp)
snapplan_add_test(test_problem_builder planner/model/test_problem_builder.cpp)
snapplan_add_test(test_vehicle_model planner/model/test_vehicle_model.cpp)
snapplan_add_test(test_nondimensional planner/formulation/test_nondimensional.cpp)
snapplan_add_test(test_min_snap_chain planner/formulation/test_min_snap_chain.cpp)
snapplan_add_test(test_inequality_constraints planner/formulation/test_inequality_constraints.cpp)
snapplan_add_test(test_joint_position_qp planner/formulation/test_joint_position_qp.cpp)
snapplan_add_test(test_flatness planner/analysis/test_flatness.cpp)
snapplan_add_test(test_feasibility planner/analysis/test_feasibility.cpp)
snapplan_add_test(test_flight_simulator planner/analysis/test_flight_simulator.cpp)
snapplan_add_test(test_problem_file planner/io/test_problem_file.cpp)
snapplan_add_test(test_plan_file planner/io/test_plan_file.cpp)
target_compile_definitions(test_plan_file PRIVATE SNAPPLAN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
snapplan_add_test(test_sampling planner/io/test_sampling.cpp)
# json_fields is internal to planner/io: its test reads the private header.
snapplan_add_test(test_json_fields planner/io/test_json_fields.cpp)
target_include_directories(test_json_fields PRIVATE ${PROJECT_SOURCE_DIR}/planner/io/src)
target_link_libraries(test_json_fields PRIVATE nlohmann_json::nlohmann_json)
snapplan_add_test(test_keyframe_planner planner/test_keyframe_planner.cpp)
snapplan_add_test(test_segment_times planner/test_segment_times.cpp)
snapplan_add_test(test_motion_limits planner/test_motion_limits.cpp)
snapplan_add_test(test_obstacle_avoidance planner/test_obstacle_avoidance.cpp)
target_compile_definitions(test_obstacle_avoidance PRIVATE SNAPPLAN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
snapplan_add_test(test_team planner/test_team.cpp)
target_compile_definitions(test_team PRIVATE SNAPPLAN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
# Bonmin (COIN-OR MINLP) is a reference in this test only, never a dependency of the product.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BONMIN REQUIRED IMPORTED_TARGET bonmin)
snapplan_add_test(test_obstacle_avoidance_bonmin planner/test_obstacle_avoidance_bonmin.cpp)
target_link_libraries(test_obstacle_avoidance_bonmin PRIVATE PkgConfig::BONMIN)
snapplan_add_test(test_messages idl/test_messages.cpp)
target_link_libraries(test_messages PRIVATE snapplan_messages)
target_compile_definitions(test_messages PRIVATE SNAPPLAN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

snapplan_add_test(test_request_book server/test_request_book.cpp)
target_link_libraries(test_request_book PRIVATE snapplan_service_policy)

# The layering of the code: includes run one way (scripts/check-includes.py).
add_test(NAME layout.includes_run_one_way COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check-includes.py)
# No function over 80 lines without a reason written next to it (scripts/check-function-length.py).
add_test(NAME layout.functions_within_80_lines
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check-function-length.py planner solvers server idl
                 client geometry benchmarks/runner python
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The service, with a real snapplan-server process (loopback-only DDS). Its cases share one
# server: they run in one CTest test, in order.
add_executable(test_service server/test_snapplan_server.cpp)
target_link_libraries(test_service PRIVATE snapplan_client nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
target_link_libraries(test_service PRIVATE snapplan_test_support)
snapplan_set_warnings(test_service)
target_compile_definitions(test_service PRIVATE SNAPPLAN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                                SNAPPLAN_PROBLEMS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/support/problems"
                                                SNAPPLAN_SERVER_PATH="$<TARGET_FILE:snapplan-server>"
                                                SNAPPLAN_CLI_PATH="$<TARGET_FILE:snapplan>")
add_dependencies(test_service snapplan-server snapplan)
add_test(NAME service.real_processes COMMAND test_service)
set_tests_properties(service.real_processes PROPERTIES TIMEOUT 300)

# Every example problem plans from the command line (the README's examples included).
file(GLOB example_problems CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.json)
foreach(problem ${example_problems})
  get_filename_component(stem ${problem} NAME_WE)
  add_test(NAME example.${stem}.validate COMMAND snapplan validate ${problem})
  add_test(NAME example.${stem}.plan
           COMMAND snapplan plan ${problem} -o ${CMAKE_CURRENT_BINARY_DIR}/${stem}.plan.json --monomial)
  add_test(NAME example.${stem}.sample
           COMMAND snapplan sample ${CMAKE_CURRENT_BINARY_DIR}/${stem}.plan.json --rate 50
                   -o ${CMAKE_CURRENT_BINARY_DIR}/${stem}.csv)
  set_tests_properties(example.${stem}.sample PROPERTIES DEPENDS example.${stem}.plan)
endforeach()

# The library example of the README, built and run.
add_executable(plan_from_code ${PROJECT_SOURCE_DIR}/examples/plan_from_code.cpp)
target_link_libraries(plan_from_code PRIVATE snapplan_planner)
snapplan_set_warnings(plan_from_code)
add_test(NAME example.plan_from_code COMMAND plan_from_code)
set_tests_properties(example.plan_from_code PROPERTIES PASS_REGULAR_EXPRESSION "quad at t = 1.5 s: z = 1 m")

# The Python module against the command line and independent NumPy evaluation.
add_test(NAME python.module COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
set_tests_properties(python.module PROPERTIES ENVIRONMENT
  "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SNAPPLAN_CLI=$<TARGET_FILE:snapplan>;SNAPPLAN_EXAMPLES=${PROJECT_SOURCE_DIR}/examples")

# The command line's export, plot (in headless chromium) and dynamics columns, each read back
# by an independent reader in Python (tests/client/cli/conftest.py plans every example).
foreach(suite export plot sample_dynamics)
  add_test(NAME cli.${suite} COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                                     ${CMAKE_CURRENT_SOURCE_DIR}/client/cli/test_${suite}.py)
  set_tests_properties(cli.${suite} PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SNAPPLAN_CLI=$<TARGET_FILE:snapplan>;SNAPPLAN_EXAMPLES=${PROJECT_SOURCE_DIR}/examples")
endforeach()
set_tests_properties(cli.plot PROPERTIES COST 900)

# The installed package: this build installed to a temporary prefix, and the planner built
# alone (no Cyclone DDS, Ipopt, NLopt, CLI11 or pybind11), each with a find_package consumer.
add_test(NAME package.install_and_consume
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package/full
                 -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/plan_from_code.cpp
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/install_and_consume.cmake)
add_test(NAME package.planner_only_build
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package/planner-only
                 -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/plan_from_code.cpp
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/install_and_consume.cmake)
# The two longest tests start first on a machine with no timing history (COST).
set_tests_properties(package.planner_only_build PROPERTIES TIMEOUT 900 COST 1000)

# The JSON Schemas agree with the examples and with the plans the command line writes.
set(example_plans)
foreach(problem ${example_problems})
  get_filename_component(stem ${problem} NAME_WE)
  list(APPEND example_plans ${CMAKE_CURRENT_BINARY_DIR}/${stem}.plan.json)
endforeach()
add_test(NAME schemas.match_examples_and_plans
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/client/cli/check_schemas.py ${PROJECT_SOURCE_DIR}/schema
                 ${example_problems} --plans ${example_plans})
foreach(problem ${example_problems})
  get_filename_component(stem ${problem} NAME_WE)
  set_property(TEST schemas.match_examples_and_plans APPEND PROPERTY DEPENDS example.${stem}.plan)
endforeach()

# Bad input on the command line: a clear message naming the field, exit code 2.
function(snapplan_add_rejection_test name expect)
  add_test(NAME cli.rejects.${name}
           COMMAND ${CMAKE_COMMAND} -DSNAPPLAN=$<TARGET_FILE:snapplan> "-DARGS=${ARGN}" "-DEXPECT=${expect}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/client/cli/expect_rejection.cmake)
endfunction()
snapplan_add_rejection_test(decreasing_times "vehicles[0].keyframes[2].t"
                            plan ${CMAKE_CURRENT_SOURCE_DIR}/support/bad_problems/decreasing_times.json -o -)
snapplan_add_rejection_test(unknown_model "vehicles[0].model"
                            plan ${CMAKE_CURRENT_SOURCE_DIR}/support/bad_problems/unknown_model.json -o -)
snapplan_add_rejection_test(invalid_on_validate "vehicles[0].model"
                            validate ${CMAKE_CURRENT_SOURCE_DIR}/support/bad_problems/unknown_model.json)
snapplan_add_rejection_test(problem_as_plan "this is a problem file"
                            sample ${PROJECT_SOURCE_DIR}/examples/three_keyframes.json)
snapplan_add_rejection_test(plan_as_problem "this is a plan file"
                            validate ${CMAKE_CURRENT_BINARY_DIR}/three_keyframes.plan.json)
set_tests_properties(cli.rejects.plan_as_problem PROPERTIES DEPENDS example.three_keyframes.plan)
snapplan_add_rejection_test(missing_file "cannot read problem file" plan ${CMAKE_CURRENT_BINARY_DIR}/no_such_problem.json)
# A bad value on the command line is CLI11's error (≥ 100), said plainly.
add_test(NAME cli.rejects.zero_sample_rate
         COMMAND snapplan sample ${CMAKE_CURRENT_BINARY_DIR}/three_keyframes.plan.json --rate 0)
set_tests_properties(cli.rejects.zero_sample_rate PROPERTIES DEPENDS example.three_keyframes.plan
                     PASS_REGULAR_EXPRESSION "--rate: must be a positive number, got 0")
# A server configuration key it does not know is an error naming it, before any DDS entity.
add_test(NAME server.rejects.unknown_config_key
         COMMAND snapplan-server --config ${CMAKE_CURRENT_SOURCE_DIR}/support/bad_server_config.toml)
set_tests_properties(server.rejects.unknown_config_key PROPERTIES TIMEOUT 20 PASS_REGULAR_EXPRESSION "parse wrokers")
add_test(NAME cli.version COMMAND snapplan --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "^snapplan ${PROJECT_VERSION}")
# "-" reads the problem from standard input.
add_test(NAME cli.plan.stdin
         COMMAND /bin/sh -c "$<TARGET_FILE:snapplan> plan - -o - -q < ${PROJECT_SOURCE_DIR}/examples/three_keyframes.json")
set_tests_properties(cli.plan.stdin PROPERTIES PASS_REGULAR_EXPRESSION "\"format\": \"snapplan.plan/1\"")
snapplan_add_rejection_test(absurd_sample_rate "--rate"
                            sample ${CMAKE_CURRENT_BINARY_DIR}/three_keyframes.plan.json --rate 1e12 -o -)
set_tests_properties(cli.rejects.absurd_sample_rate PROPERTIES DEPENDS example.three_keyframes.plan)
snapplan_add_rejection_test(zero_time_scale "--time"
                            scale ${CMAKE_CURRENT_BINARY_DIR}/three_keyframes.plan.json --time 0 -o -)
set_tests_properties(cli.rejects.zero_time_scale PROPERTIES DEPENDS example.three_keyframes.plan)
add_test(NAME cli.scale.example
         COMMAND snapplan scale ${CMAKE_CURRENT_BINARY_DIR}/three_keyframes.plan.json --time 2
                 -o ${CMAKE_CURRENT_BINARY_DIR}/three_keyframes.scaled.plan.json)
set_tests_properties(cli.scale.example PROPERTIES DEPENDS example.three_keyframes.plan
                     PASS_REGULAR_EXPRESSION "time-scaled by 2")

# --fit-limits slows an infeasible plan to its minimal feasible time scale, and says so;
# the report in the file is then feasible (checked by the schema test's plan and the text).
add_test(NAME cli.plan.fit_limits
         COMMAND snapplan plan ${PROJECT_SOURCE_DIR}/examples/too_fast.json --fit-limits
                 -o ${CMAKE_CURRENT_BINARY_DIR}/too_fast.fitted.plan.json)
set_tests_properties(cli.plan.fit_limits PROPERTIES
                     PASS_REGULAR_EXPRESSION "feasibility: feasible[^\n]*\n *slowed by alpha = 2\\.1")
# Flyability in the contract: --require-feasible fails an unflyable plan with exit 6 naming
# the limit; --fit-limits 0.9 plans it with 10 % in hand, and flying that plan neither
# saturates a rotor nor leaves 5 cm of error (the report's rotor commands Ω + Ω̇/k_m are within
# the limits); fly --max-error fails (exit 6) the unfitted plan, whose rotor commands saturate.
function(snapplan_add_exit_test name code expect)
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DSNAPPLAN=$<TARGET_FILE:snapplan> "-DARGS=${ARGN}" "-DEXPECT=${expect}" -DCODE=${code}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/client/cli/expect_rejection.cmake)
endfunction()
snapplan_add_exit_test(cli.plan.require_feasible 6 "cannot be shown to fly"
                       plan ${PROJECT_SOURCE_DIR}/examples/too_fast.json --require-feasible
                       -o ${CMAKE_CURRENT_BINARY_DIR}/too_fast.unflyable.plan.json)
add_test(NAME cli.plan.fit_limits_margin
         COMMAND snapplan plan ${PROJECT_SOURCE_DIR}/examples/too_fast.json --fit-limits 0.9 --require-feasible
                 -o ${CMAKE_CURRENT_BINARY_DIR}/too_fast.margin.plan.json)
add_test(NAME cli.fly.max_error.tracked
         COMMAND snapplan fly ${CMAKE_CURRENT_BINARY_DIR}/three_hoops.plan.json --max-error 0.05)
set_tests_properties(cli.fly.max_error.tracked PROPERTIES DEPENDS example.three_hoops.plan)
snapplan_add_exit_test(cli.fly.max_error.saturated 6 "clamped to its range"
                       fly ${CMAKE_CURRENT_BINARY_DIR}/too_fast.plan.json --max-error 1)
set_tests_properties(cli.fly.max_error.saturated PROPERTIES DEPENDS example.too_fast.plan)
add_test(NAME cli.fly.max_error.fitted_with_margin
         COMMAND snapplan fly ${CMAKE_CURRENT_BINARY_DIR}/too_fast.margin.plan.json --max-error 0.05)
set_tests_properties(cli.fly.max_error.fitted_with_margin PROPERTIES DEPENDS cli.plan.fit_limits_margin
                     PASS_REGULAR_EXPRESSION "saturated 0 s")
# The §6.3.3 fallback example plans with the final velocity free and reports it.
set_tests_properties(example.safety_fallback.plan PROPERTIES PASS_REGULAR_EXPRESSION "with the final velocity free")

# snapplan fly: the closed-loop check of a plan file, with the flown trajectory as CSV.
add_test(NAME cli.fly.example
         COMMAND snapplan fly ${CMAKE_CURRENT_BINARY_DIR}/three_hoops.plan.json
                 --csv ${CMAKE_CURRENT_BINARY_DIR}/three_hoops.flight.csv)
set_tests_properties(cli.fly.example PROPERTIES DEPENDS example.three_hoops.plan
                     PASS_REGULAR_EXPRESSION "position error: RMSE [0-9.e-]+ cm")
snapplan_add_rejection_test(fly_negative_mass "parameters.mass"
                            fly ${CMAKE_CURRENT_SOURCE_DIR}/support/bad_plans/negative_mass.plan.json)

# A plan that clips an obstacle between its steps is reported, never returned as a plan.
add_test(NAME cli.plan.collision
         COMMAND snapplan plan ${CMAKE_CURRENT_SOURCE_DIR}/support/problems/clipped_wall.json
                 -o ${CMAKE_CURRENT_BINARY_DIR}/clipped_wall.plan.json)
set_tests_properties(cli.plan.collision PROPERTIES
                     PASS_REGULAR_EXPRESSION "collision: vehicle \"quad\" collides with obstacle \"wall\" at t = ")

# The benchmark runner (docs/benchmarks.md): its library, then snapplan-bench end to end with
# real processes (a snapplan-server for --service).
snapplan_add_test(test_bench_report benchmarks/runner/test_report.cpp)
target_link_libraries(test_bench_report PRIVATE snapplan_bench_runner)
snapplan_add_test(test_bench_suite benchmarks/runner/test_suite.cpp)
target_link_libraries(test_bench_suite PRIVATE snapplan_bench_runner)
add_test(NAME bench.snapplan_bench_end_to_end
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/test_snapplan_bench.py
                 $<TARGET_FILE:snapplan-bench> $<TARGET_FILE:snapplan-server> $<TARGET_FILE:snapplan> ${PROJECT_SOURCE_DIR})
set_tests_properties(bench.snapplan_bench_end_to_end PROPERTIES TIMEOUT 600)

# A client older than today's PlanRequest (only its first five members), with real processes.
find_package(CycloneDDS 0.10 REQUIRED)
idlc_generate(TARGET older_request_idl FILES server/older_request.idl DEFAULT_EXTENSIBILITY appendable)
add_executable(older_client server/older_client.cpp)
target_link_libraries(older_client PRIVATE older_request_idl snapplan_messages)
snapplan_set_warnings(older_client)
add_test(NAME service.older_client
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/server/test_older_client.py $<TARGET_FILE:snapplan-server>
                 $<TARGET_FILE:older_client> $<TARGET_FILE:snapplan> ${PROJECT_SOURCE_DIR}/examples/three_keyframes.json)

# DDS Security with real processes (docs/security.md): a test CA and identities made by
# scripts/make-security.sh, a secured server, clients with and without identities, and a
# participant that tries to read other clients' replies (reply_watcher).
add_executable(reply_watcher server/reply_watcher.cpp)
target_link_libraries(reply_watcher PRIVATE snapplan_messages)
snapplan_set_warnings(reply_watcher)
add_test(NAME service.security
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/server/test_security.py $<TARGET_FILE:snapplan-server>
                 $<TARGET_FILE:snapplan> $<TARGET_FILE:reply_watcher> ${PROJECT_SOURCE_DIR}/scripts/make-security.sh
                 ${PROJECT_SOURCE_DIR}/examples/three_keyframes.json)

# The ROS 2 service on the wire (docs/ros2.md): requests encoded and responses decoded by the
# test itself from rmw_cyclonedds's conventions, moved to and from a real server by
# ros_wire_peer.
add_executable(ros_wire_peer server/ros_wire_peer.cpp)
target_link_libraries(ros_wire_peer PRIVATE snapplan_messages)
snapplan_set_warnings(ros_wire_peer)
add_test(NAME service.ros_wire
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/server/test_ros_wire.py $<TARGET_FILE:snapplan-server>
                 $<TARGET_FILE:snapplan> $<TARGET_FILE:ros_wire_peer> ${PROJECT_SOURCE_DIR}/examples/three_keyframes.json)

# The fuzz targets (tests/fuzz/, docs/fuzzing.md): the `fuzz` preset built with clang into
# build/fuzz/, then each target run over its seeds and regression inputs and for 20 000
# inputs in all: a crash, a broken invariant, an input over 20 s or over 4 GB fails it.
find_program(SNAPPLAN_CLANGXX clang++)
if(NOT SNAPPLAN_CLANGXX)
  message(FATAL_ERROR "the tests build the fuzz targets with clang: run scripts/install-deps.sh")
endif()
add_test(NAME fuzz.build COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh build)
set_tests_properties(fuzz.build PROPERTIES FIXTURES_SETUP fuzz_targets TIMEOUT 1500 COST 1000)
foreach(target fuzz_problem_file fuzz_plan_file fuzz_plan_request)
  # A fixed seed: the same 20 000 inputs on every machine with the same corpus.
  add_test(NAME fuzz.smoke.${target} COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --no-build ${target} 20000 -seed=1)
  set_tests_properties(fuzz.smoke.${target} PROPERTIES FIXTURES_REQUIRED fuzz_targets TIMEOUT 600)
endforeach()

# The planner-only and fuzz builds compile with two jobs and chromium starts a browser per case: the
# tests of real DDS processes, whose clients resend after 1 s, do not share the machine with
# them (under that load a resend overtook a stored reply and a request was solved twice).
set_tests_properties(package.planner_only_build fuzz.build cli.plot service.real_processes service.older_client
                     service.security service.ros_wire bench.snapplan_bench_end_to_end
                     PROPERTIES RESOURCE_LOCK machine_load)
