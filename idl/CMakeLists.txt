# The service's DDS types (snapplan.idl → C by idlc) and the one mapping between them and
# the planner's problems and plans. idlc_generate makes an INTERFACE library whose .c would
# be compiled into every consumer; it is compiled once here, into snapplan_messages.
find_package(CycloneDDS 0.10 REQUIRED)
idlc_generate(TARGET snapplan_idl_generated FILES snapplan.idl DEFAULT_EXTENSIBILITY appendable)
snapplan_add_library(snapplan_messages
  SOURCES src/messages.cpp src/dds.cpp
  PUBLIC_DEPENDS snapplan_planner CycloneDDS::ddsc
  PRIVATE_DEPENDS snapplan_idl_generated)
target_include_directories(snapplan_messages PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
