# The service's policy (queue order, repeats, cancels, deadlines, limits), without DDS
# entities: tested in-process (tests/server/test_request_book.cpp).
snapplan_add_library(snapplan_service_policy
  SOURCES src/request_book.cpp
  PUBLIC_DEPENDS snapplan_model snapplan_messages)

# snapplan-server: the DDS plumbing around the policy.
add_executable(snapplan-server snapplan_server.cpp)
target_link_libraries(snapplan-server PRIVATE snapplan_service_policy snapplan_messages CLI11::CLI11 Threads::Threads)
snapplan_set_warnings(snapplan-server)
target_compile_definitions(snapplan-server PRIVATE SNAPPLAN_VERSION="${PROJECT_VERSION}")
