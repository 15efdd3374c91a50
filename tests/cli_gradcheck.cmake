# CLI tests of `spatialchain gradcheck` (included from tests/CMakeLists.txt). Each runs the
# command through tests/cli/run_gradcheck.cmake, which checks the exit code and the JSON.
if(TARGET spatialchain AND TARGET sc_gradcheck)
  set(_gc_runner ${CMAKE_CURRENT_LIST_DIR}/cli/run_gradcheck.cmake)
  function(sc_gradcheck_cli_test name rc)
    cmake_parse_arguments(G "" "STDERR;SAMPLES" "ARGS" ${ARGN})
    add_test(NAME ${name}
             COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:spatialchain> "-DARGS=${G_ARGS}"
                     -DEXPECT_RC=${rc} "-DEXPECT_STDERR=${G_STDERR}" -DEXPECT_SAMPLES=${G_SAMPLES}
                     -P ${_gc_runner}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(${name} PROPERTIES LABELS cli TIMEOUT 300)
  endfunction()
  # The shipped robot, every problem set, every form and α method (few samples: CI budget).
  sc_gradcheck_cli_test(cli_gradcheck_shipped_robot 0
                        ARGS gradcheck --samples 4 --sos-samples 1 --json)
  # A sidecar-less URDF with URDF primitives only (boxes, cylinder, spheres).
  sc_gradcheck_cli_test(cli_gradcheck_sidecar_less_urdf 0
                        ARGS gradcheck --robot tests/data/test_arm.urdf --sidecar none --samples 4
                             --sos-samples 2 --json)
  # The second shipped robot (7-DOF Panda-kinematics arm on the same base: 10 stages).
  sc_gradcheck_cli_test(cli_gradcheck_panda 0
                        ARGS gradcheck --robot data/robots/panda_mobile.urdf --samples 4
                             --sos-samples 1 --json)
  # Replaying one sample checks exactly one point per model.
  sc_gradcheck_cli_test(cli_gradcheck_replay_one_sample 0 SAMPLES 1
                        ARGS gradcheck --problems collision --no-sos --seed 5 --sample 3 --json)
  # An unreachable tolerance: models fail (not "kinks"), exit code 1, "pass": false.
  sc_gradcheck_cli_test(cli_gradcheck_failure_exits_1 1 STDERR "a model failed"
                        ARGS gradcheck --problems default --samples 2 --tolerance 1e-15 --json)
  # Misuse: exit code 2 and a message naming what is wrong.
  sc_gradcheck_cli_test(cli_gradcheck_unknown_set 2 STDERR "unknown problem set 'nope'"
                        ARGS gradcheck --problems nope)
  sc_gradcheck_cli_test(cli_gradcheck_missing_robot 2 STDERR "no_such.urdf"
                        ARGS gradcheck --robot no_such.urdf)
endif()
