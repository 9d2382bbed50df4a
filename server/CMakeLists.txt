add_executable(snapplan-server snapplan_server.cpp)
target_link_libraries(snapplan-server PRIVATE snapplan_messages CLI11::CLI11 Threads::Threads)
snapplan_set_warnings(snapplan-server)
