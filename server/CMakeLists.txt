# The service's policy (queue order, repeats, cancels, deadlines, limits), without DDS
# entities: tested in-process (tests/server/test_request_book.cpp).
snapplan_add_library(snapplan_service_policy INTERNAL
  SOURCES src/request_book.cpp src/ros_service.cpp
  PUBLIC_DEPENDS snapplan_model snapplan_messages
  PRIVATE_DEPENDS snapplan_io)

# snapplan-server: the DDS plumbing around the policy.
snapplan_add_program(snapplan-server SOURCES snapplan_server.cpp
  LIBRARIES snapplan_service_policy snapplan_messages snapplan_planner CLI11::CLI11 Threads::Threads)
