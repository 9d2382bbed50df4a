# One-line helpers shared by every folder: warnings are set per target, never globally.
function(snapplan_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(SNAPPLAN_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# snapplan_add_library(name [INTERNAL] SOURCES ... [PUBLIC_DEPENDS ...] [PRIVATE_DEPENDS ...])
# — a static library with a public include tree at <folder>/include. Unless INTERNAL, it is
# installed with its headers and exported as snapplan::<name without "snapplan_">
# (docs/packaging.md).
function(snapplan_add_library name)
  cmake_parse_arguments(ARG "INTERNAL" "" "SOURCES;PUBLIC_DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPENDS} PRIVATE ${ARG_PRIVATE_DEPENDS})
  snapplan_set_warnings(${name})
  if(NOT ARG_INTERNAL)
    string(REGEX REPLACE "^snapplan_" "" export_name ${name})
    set_target_properties(${name} PROPERTIES EXPORT_NAME ${export_name})
    add_library(snapplan::${export_name} ALIAS ${name})
    install(TARGETS ${name} EXPORT snapplanTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endfunction()

# snapplan_add_program(name source... LIBRARIES ...) — a command-line program, installed.
function(snapplan_add_program name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES})
  snapplan_set_warnings(${name})
  target_compile_definitions(${name} PRIVATE SNAPPLAN_VERSION="${PROJECT_VERSION}")
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
