# The controller cannot reach the world: nothing under apps/control includes spatialchain/sim/,
# and sc_control's whole link closure (with its include directories) holds no sim code.

if(NOT TARGET sc_control)
  return()  # apps/ left out of this build tree (SC_SKIP_DIRS)
endif()

# Transitive link closure of a target (LINK_LIBRARIES + INTERFACE_LINK_LIBRARIES, $<LINK_ONLY:>
# unwrapped); other generator expressions are kept verbatim so that the check still sees them.
function(sc_link_closure target out_var)
  set(seen "")
  set(queue ${target})
  while(queue)
    list(POP_FRONT queue t)
    if(t IN_LIST seen OR NOT TARGET ${t})
      continue()
    endif()
    list(APPEND seen ${t})
    get_target_property(imported ${t} IMPORTED)
    get_target_property(type ${t} TYPE)
    set(deps "")
    if(NOT imported AND NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(direct ${t} LINK_LIBRARIES)
      if(direct)
        list(APPEND deps ${direct})
      endif()
    endif()
    get_target_property(iface ${t} INTERFACE_LINK_LIBRARIES)
    if(iface)
      list(APPEND deps ${iface})
    endif()
    foreach(d ${deps})
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" d "${d}")
      if(TARGET ${d})
        list(APPEND queue ${d})
      else()
        list(APPEND seen "${d}")
      endif()
    endforeach()
  endwhile()
  list(REMOVE_DUPLICATES seen)
  set(${out_var} ${seen} PARENT_SCOPE)
endfunction()

sc_link_closure(sc_control SC_CONTROL_CLOSURE)
set(lines "")
foreach(item ${SC_CONTROL_CLOSURE})
  string(APPEND lines "link ${item}\n")
  if(TARGET ${item})
    get_target_property(dirs ${item} INTERFACE_INCLUDE_DIRECTORIES)
    if(dirs)
      foreach(dir ${dirs})
        string(APPEND lines "include ${dir}\n")
      endforeach()
    endif()
  endif()
endforeach()
get_target_property(own_dirs sc_control INCLUDE_DIRECTORIES)
foreach(dir ${own_dirs})
  string(APPEND lines "include ${dir}\n")
endforeach()
set(SC_CONTROL_LINKS_FILE ${CMAKE_CURRENT_BINARY_DIR}/sc_control_closure.txt)
file(GENERATE OUTPUT ${SC_CONTROL_LINKS_FILE} CONTENT "${lines}")

set(check ${CMAKE_CURRENT_SOURCE_DIR}/check_control_isolation.cmake)
add_test(NAME control_does_not_reach_sim
         COMMAND ${CMAKE_COMMAND} -DCONTROL_DIR=${PROJECT_SOURCE_DIR}/apps/control
                 -DCLOSURE_FILE=${SC_CONTROL_LINKS_FILE} -P ${check})
set_tests_properties(control_does_not_reach_sim PROPERTIES LABELS unit)

# The check itself catches both leaks (fixtures: a header including sim/, a closure with sc_sim).
add_test(NAME control_isolation_check_catches_include
         COMMAND ${CMAKE_COMMAND} -DCONTROL_DIR=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/leaky
                 -DCLOSURE_FILE=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/clean_closure.txt -P ${check})
set_tests_properties(control_isolation_check_catches_include PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "leaky_controller.h:4: includes spatialchain/sim/")
foreach(leak link include)
  add_test(NAME control_isolation_check_catches_${leak}_dir
           COMMAND ${CMAKE_COMMAND} -DCONTROL_DIR=${PROJECT_SOURCE_DIR}/apps/control
                   -DCLOSURE_FILE=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/leaky_closure.txt
                   -P ${check})
endforeach()
set_tests_properties(control_isolation_check_catches_link_dir PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "sc_control links sc_sim")
set_tests_properties(control_isolation_check_catches_include_dir PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "include directory /somewhere/apps/sim/include")
