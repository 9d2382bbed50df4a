# The installed package (docs/packaging.md): exported targets snapplan::<part>, a generated
# snapplanConfig.cmake with its version file, the schemas, examples and DDS Security
# templates, and a Debian package
# through CPack (cpack -G DEB in the build folder).
include(CMakePackageConfigHelpers)
set(SNAPPLAN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/snapplan)
install(EXPORT snapplanTargets NAMESPACE snapplan:: DESTINATION ${SNAPPLAN_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/snapplanConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/snapplanConfig.cmake INSTALL_DESTINATION ${SNAPPLAN_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/snapplanConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/snapplanConfig.cmake ${PROJECT_BINARY_DIR}/snapplanConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindSuiteSparseLdl.cmake
        DESTINATION ${SNAPPLAN_CMAKE_DIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/schema/ DESTINATION ${CMAKE_INSTALL_DATADIR}/snapplan/schema)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/snapplan/examples)
# DDS Security: the governance and grant templates with the script that signs them
# (docs/security.md), which finds the templates beside itself.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/idl/security/ DESTINATION ${CMAKE_INSTALL_DATADIR}/snapplan/security)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/make-security.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/snapplan/security)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/snapplan)

set(CPACK_PACKAGE_NAME snapplan)
set(CPACK_PACKAGE_VENDOR "snapplan")
set(CPACK_PACKAGE_CONTACT "snapplan maintainers <snapplan@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Minimum-snap trajectory planning for quadrotors and quadrotor teams")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# The run-time libraries the programs link (dpkg-shlibdeps finds their versions) and the
# headers a consumer of the static libraries compiles against.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libeigen3-dev, libsuitesparse-dev, libfcl-dev, nlohmann-json3-dev")
if(SNAPPLAN_WITH_IPOPT)
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", coinor-libipopt-dev")
endif()
if(SNAPPLAN_WITH_NLOPT)
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", libnlopt-cxx-dev")
endif()
if(SNAPPLAN_WITH_SERVICE)
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", cyclonedds-dev")
endif()
include(CPack)
