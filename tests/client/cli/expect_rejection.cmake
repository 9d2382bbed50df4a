# Runs `snapplan ARGS…`: it must exit with code CODE (default 2: invalid input, never a
# crash) and its error output must contain EXPECT (the field or limit at fault).
#   -DSNAPPLAN=<binary> -DARGS=<;-list> -DEXPECT=<text> [-DCODE=<exit code>]
if(NOT DEFINED CODE)
  set(CODE 2)
endif()
execute_process(COMMAND ${SNAPPLAN} ${ARGS} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code STREQUAL "${CODE}")
  message(FATAL_ERROR "expected exit code ${CODE}, got ${code}\n${out}${err}")
endif()
string(FIND "${err}" "${EXPECT}" position)
if(position EQUAL -1)
  message(FATAL_ERROR "the error does not name ${EXPECT}:\n${err}")
endif()
message(STATUS "rejected as expected:\n${err}")
