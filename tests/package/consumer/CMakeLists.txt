# A project that uses an installed snapplan as a user's would (tests/package/install_and_consume.cmake
# builds it against a temporary prefix): the README's library example, from find_package.
cmake_minimum_required(VERSION 3.25)
project(snapplan_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(snapplan 0.1 REQUIRED)
add_executable(plan_from_code ${SNAPPLAN_EXAMPLE})
target_link_libraries(plan_from_code PRIVATE snapplan::planner)
if(snapplan_WITH_SERVICE AND NOT TARGET snapplan::client)
  message(FATAL_ERROR "a package with the service lacks snapplan::client")
endif()
