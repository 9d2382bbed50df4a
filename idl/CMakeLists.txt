# The service's DDS types (snapplan.idl, and snapplan_ros.idl for the ROS 2 wire → C by idlc) and the one mapping between them and
# the planner's problems and plans. idlc_generate makes an INTERFACE library whose .c would
# be compiled into every consumer; it is compiled once here, into snapplan_messages, and
# the generated header is installed beside the headers that include it.
find_package(CycloneDDS 0.10 REQUIRED)
idlc_generate(TARGET snapplan_idl_generated FILES snapplan.idl DEFAULT_EXTENSIBILITY final)
# The ROS 2 types without XTypes type information, as rmw_cyclonedds's own types come: a peer
# that has none is matched by type name, and this one then by name too (docs/ros2.md).
idlc_generate(TARGET snapplan_ros_idl_generated FILES snapplan_ros.idl DEFAULT_EXTENSIBILITY final NO_TYPE_INFO)
snapplan_add_library(snapplan_messages
  SOURCES src/messages.cpp src/dds.cpp src/participant.cpp
  PUBLIC_DEPENDS snapplan_model CycloneDDS::ddsc
  PRIVATE_DEPENDS $<BUILD_INTERFACE:snapplan_idl_generated> $<BUILD_INTERFACE:snapplan_ros_idl_generated>)
target_include_directories(snapplan_messages PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/snapplan.h ${CMAKE_CURRENT_BINARY_DIR}/snapplan_ros.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/snapplan/idl)
