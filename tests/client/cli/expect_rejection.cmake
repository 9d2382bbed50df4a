# Runs `snapplan ARGS…`: it must exit with code 2 (invalid input, never a crash) and its
# error output must contain EXPECT (the field at fault).
#   -DSNAPPLAN=<binary> -DARGS=<;-list> -DEXPECT=<text>
execute_process(COMMAND ${SNAPPLAN} ${ARGS} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code STREQUAL "2")
  message(FATAL_ERROR "expected exit code 2, got ${code}\n${out}${err}")
endif()
string(FIND "${err}" "${EXPECT}" position)
if(position EQUAL -1)
  message(FATAL_ERROR "the error does not name ${EXPECT}:\n${err}")
endif()
message(STATUS "rejected as expected:\n${err}")
