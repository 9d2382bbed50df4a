# snapplan::Client (plans through a snapplan-server) and the `snapplan` command line.
snapplan_add_library(snapplan_client
  SOURCES src/client.cpp
  PUBLIC_DEPENDS snapplan_messages)

add_executable(snapplan snapplan_main.cpp)
target_link_libraries(snapplan PRIVATE snapplan_planner snapplan_client CLI11::CLI11)
snapplan_set_warnings(snapplan)
