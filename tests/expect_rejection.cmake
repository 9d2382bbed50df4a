# Runs `snapplan plan` on a bad problem: it must exit 2 and name the field at fault, which
# the problem file states in its "description" as "expect: <path>".
file(READ ${PROBLEM} text)
string(REGEX MATCH "expect: ([^\"]+)" _ "${text}")
set(expected_path "${CMAKE_MATCH_1}")
execute_process(COMMAND ${SNAPPLAN} plan ${PROBLEM} -o -
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 2)
  message(FATAL_ERROR "expected exit code 2, got ${code}\n${out}${err}")
endif()
string(FIND "${err}" "${expected_path}" position)
if(position EQUAL -1)
  message(FATAL_ERROR "the error does not name ${expected_path}:\n${err}")
endif()
message(STATUS "rejected as expected:\n${err}")
