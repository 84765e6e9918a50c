# cmake -DCMD="prog;arg;..." -DEXPECT="regex" -P expect_failure.cmake
# Passes when the command exits non-zero, prints a one-line error matching EXPECT on stderr, and
# did not crash (no signal, no "terminate called", no sanitizer report).
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 60)
if(rc STREQUAL "0")
  message(FATAL_ERROR "expected a non-zero exit, got 0\nstdout: ${out}\nstderr: ${err}")
endif()
if(NOT rc MATCHES "^[0-9]+$")
  message(FATAL_ERROR "command did not exit normally: ${rc}\nstderr: ${err}")
endif()
if(err MATCHES "terminate called|Segmentation|AddressSanitizer|core dumped")
  message(FATAL_ERROR "command crashed:\n${err}")
endif()
if(NOT err MATCHES "${EXPECT}")
  message(FATAL_ERROR "stderr does not match '${EXPECT}':\n${err}")
endif()
message(STATUS "exit ${rc}: ${err}")
