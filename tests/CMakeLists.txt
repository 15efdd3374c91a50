# sc_add_test(NAME SOURCES ... LIBS ... [LABELS ...]): one GoogleTest executable; every test in
# it is registered with CTest. Label "unit" (the default) is what the asan preset runs.
function(sc_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  # While a test is being written its sources may not exist yet; CI insists they do.
  foreach(src ${T_SOURCES})
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
      if(DEFINED ENV{CI})
        message(FATAL_ERROR "test ${name}: missing source ${src}")
      endif()
      message(WARNING "test ${name}: skipped, ${src} does not exist yet")
      return()
    endif()
  endforeach()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main spatialchain_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE SC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             SC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 120)
endfunction()

# sc_count_allocations(TARGET): the binary includes tests/common/allocation_counter.h, whose
# malloc / calloc / realloc wrappers need the link-time --wrap.
function(sc_count_allocations target)
  if(TARGET ${target})
    target_link_options(${target} PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
  endif()
endfunction()

foreach(dir common formulation solvers sos regions apps control report python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST SC_SKIP_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()

# CLI tests of `spatialchain gradcheck` (apps/cli/cmd_gradcheck.cc).
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_gradcheck.cmake)
# Exit codes of every command (the rule in apps/cli/command.h).
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_exit_codes.cmake)
