# snapplan::Client: the C++ library that plans through a snapplan-server over DDS.
snapplan_add_library(snapplan_client
  SOURCES src/client.cpp
  PUBLIC_DEPENDS snapplan_messages)

# The `snapplan` command line: offline planning from files, export, and calls to a server.
add_subdirectory(cli)
