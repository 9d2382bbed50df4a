# The `snapplan` command line: validate, plan, sample, scale, fly, export and plot (offline,
# from files) and call (through snapplan::Client, with the service).
set(sources snapplan_main.cpp cli_support.cpp)
set(libraries snapplan_planner CLI11::CLI11)
if(SNAPPLAN_WITH_SERVICE)
  list(APPEND sources call_command.cpp)
  list(APPEND libraries snapplan_client)
endif()
snapplan_add_program(snapplan SOURCES ${sources} LIBRARIES ${libraries})
target_compile_definitions(snapplan PRIVATE SNAPPLAN_WITH_SERVICE=$<BOOL:${SNAPPLAN_WITH_SERVICE}>)
