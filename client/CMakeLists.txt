add_executable(snapplan snapplan_main.cpp)
target_link_libraries(snapplan PRIVATE snapplan_planner CLI11::CLI11)
snapplan_set_warnings(snapplan)
