# The `snapplan` command line: validate, plan, sample, scale, fly (offline, from files) and
# call (through snapplan::Client).
add_executable(snapplan snapplan_main.cpp)
target_link_libraries(snapplan PRIVATE snapplan_planner snapplan_client CLI11::CLI11)
snapplan_set_warnings(snapplan)
target_compile_definitions(snapplan PRIVATE SNAPPLAN_VERSION="${PROJECT_VERSION}")
