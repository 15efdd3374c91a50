cmake_minimum_required(VERSION 3.25)
# cmake -DCLI=... -DARGS=a;b;c -DEXPECT_RC=n [-DEXPECT_STDERR=regex] [-DEXPECT_STDOUT=regex]
#       -P run_exit_code.cmake
# Runs the CLI once; checks the exit code, that stderr names what is wrong and the output.
execute_process(COMMAND ${CLI} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                TIMEOUT 120)
if(NOT rc EQUAL EXPECT_RC)
  message(FATAL_ERROR "spatialchain ${ARGS}: exit code ${rc}, expected ${EXPECT_RC}\n"
                      "stderr: ${err}\nstdout: ${out}")
endif()
if(EXPECT_STDERR AND NOT err MATCHES "${EXPECT_STDERR}")
  message(FATAL_ERROR "spatialchain ${ARGS}: stderr does not match '${EXPECT_STDERR}': ${err}")
endif()
if(EXPECT_STDOUT AND NOT out MATCHES "${EXPECT_STDOUT}")
  message(FATAL_ERROR "spatialchain ${ARGS}: stdout does not match '${EXPECT_STDOUT}': ${out}")
endif()
message(STATUS "exit code ${rc}")
