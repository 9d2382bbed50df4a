# SuiteSparse 5.12 on Debian ships neither a CMake config nor a .pc file
# (docs/dependencies.md): find the headers and the libraries we use (LDL, AMD) by hand.
find_path(SuiteSparseLdl_INCLUDE_DIR ldl.h PATH_SUFFIXES suitesparse)
find_library(SuiteSparseLdl_LDL_LIBRARY ldl)
find_library(SuiteSparseLdl_AMD_LIBRARY amd)
find_library(SuiteSparseLdl_CONFIG_LIBRARY suitesparseconfig)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SuiteSparseLdl REQUIRED_VARS
  SuiteSparseLdl_INCLUDE_DIR SuiteSparseLdl_LDL_LIBRARY SuiteSparseLdl_AMD_LIBRARY
  SuiteSparseLdl_CONFIG_LIBRARY)

if(SuiteSparseLdl_FOUND AND NOT TARGET SuiteSparse::ldl)
  add_library(SuiteSparse::ldl INTERFACE IMPORTED)
  set_target_properties(SuiteSparse::ldl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparseLdl_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES
      "${SuiteSparseLdl_LDL_LIBRARY};${SuiteSparseLdl_AMD_LIBRARY};${SuiteSparseLdl_CONFIG_LIBRARY}")
endif()
