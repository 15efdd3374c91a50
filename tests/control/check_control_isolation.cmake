# cmake -DCONTROL_DIR=<dir> -DCLOSURE_FILE=<file> -P check_control_isolation.cmake
# Fails (naming every offence) when a source under CONTROL_DIR includes spatialchain/sim/ or
# when the link closure file ("link X" / "include DIR" lines) names sim code.
foreach(var CONTROL_DIR CLOSURE_FILE)
  if(NOT DEFINED ${var} OR NOT EXISTS "${${var}}")
    message(FATAL_ERROR "check_control_isolation: ${var} missing or not found: '${${var}}'")
  endif()
endforeach()

set(offences "")
file(GLOB_RECURSE sources "${CONTROL_DIR}/*.h" "${CONTROL_DIR}/*.hpp" "${CONTROL_DIR}/*.cc"
     "${CONTROL_DIR}/*.cpp")
list(LENGTH sources count)
if(count EQUAL 0)
  message(FATAL_ERROR "check_control_isolation: no sources under ${CONTROL_DIR}")
endif()
foreach(src ${sources})
  file(STRINGS "${src}" lines)
  set(n 0)
  foreach(line IN LISTS lines)
    math(EXPR n "${n} + 1")
    if(line MATCHES "^[ \t]*#[ \t]*include[ \t]*[<\"]spatialchain/sim/")
      string(APPEND offences "  ${src}:${n}: includes spatialchain/sim/\n")
    endif()
  endforeach()
endforeach()

file(STRINGS "${CLOSURE_FILE}" entries)
foreach(entry IN LISTS entries)
  if(entry MATCHES "^link (sc_sim|sc_apps|sc_compare)$")
    string(APPEND offences "  sc_control links ${CMAKE_MATCH_1}\n")
  elseif(entry MATCHES "^include (.*apps/sim(/.*)?)$")
    string(APPEND offences "  sc_control sees the include directory ${CMAKE_MATCH_1}\n")
  endif()
endforeach()

if(offences)
  message(FATAL_ERROR "apps/control reaches the simulator:\n${offences}")
endif()
message(STATUS "apps/control: ${count} sources, none include sim/; "
               "${CLOSURE_FILE} names no sim code")
