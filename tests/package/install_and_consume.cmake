# Installs snapplan to a temporary prefix and builds and runs a consumer against it
# (tests/package/consumer). Two ways, each a CTest test (tests/CMakeLists.txt):
#   -DBUILD_DIR=<build>            install that build (everything: the service too);
#   -DSOURCE_DIR=<source>          configure and build the planner alone first, with Cyclone
#                                  DDS, Ipopt, NLopt, CLI11 and pybind11 made unfindable.
# -DWORK_DIR=<scratch folder> -DEXAMPLE=<examples/plan_from_code.cpp>
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "failed (${code}): ${ARGN}\n${out}\n${err}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

if(SOURCE_DIR)
  set(BUILD_DIR ${WORK_DIR}/planner-only)
  run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${BUILD_DIR} -DCMAKE_BUILD_TYPE=Release
      -DSNAPPLAN_WITH_SERVICE=OFF -DSNAPPLAN_WITH_IPOPT=OFF -DSNAPPLAN_WITH_NLOPT=OFF -DSNAPPLAN_BUILD_TOOLS=OFF
      -DSNAPPLAN_WITH_PYTHON=OFF -DSNAPPLAN_BUILD_TESTS=OFF -DSNAPPLAN_BUILD_BENCHMARKS=OFF
      -DCMAKE_DISABLE_FIND_PACKAGE_CycloneDDS=ON -DCMAKE_DISABLE_FIND_PACKAGE_NLopt=ON
      -DCMAKE_DISABLE_FIND_PACKAGE_CLI11=ON -DCMAKE_DISABLE_FIND_PACKAGE_pybind11=ON
      -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON)
  run(${CMAKE_COMMAND} --build ${BUILD_DIR} -j2)
endif()
set(prefix ${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(installed include/snapplan/planner/keyframe_planner.h lib/cmake/snapplan/snapplanConfig.cmake
                  share/snapplan/schema share/snapplan/examples/three_keyframes.json share/doc/snapplan/LICENSE)
  if(NOT EXISTS ${prefix}/${installed})
    message(FATAL_ERROR "not installed: ${installed}")
  endif()
endforeach()

set(consumer ${WORK_DIR}/consumer)
run(${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR}/consumer -B ${consumer} -DCMAKE_PREFIX_PATH=${prefix}
    -DSNAPPLAN_EXAMPLE=${EXAMPLE})
run(${CMAKE_COMMAND} --build ${consumer})
run(${consumer}/plan_from_code)
if(NOT output MATCHES "quad at t = 1.5 s: z = 1 m")
  message(FATAL_ERROR "the consumer planned something else:\n${output}")
endif()
message(STATUS "installed to ${prefix}; the consumer planned: ${output}")
