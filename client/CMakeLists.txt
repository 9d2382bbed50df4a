# snapplan::Client: the C++ library that plans through a snapplan-server over DDS.
if(SNAPPLAN_WITH_SERVICE)
  snapplan_add_library(snapplan_client
    SOURCES src/client.cpp
    PUBLIC_DEPENDS snapplan_messages)
endif()

# The `snapplan` command line: offline planning from files, export, and calls to a server.
if(SNAPPLAN_BUILD_TOOLS)
  add_subdirectory(cli)
endif()
