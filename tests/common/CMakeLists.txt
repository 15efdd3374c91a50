# sc_test_examples: example stage-wise problems shared by the backend tests and benchmarks.
add_library(sc_test_examples example_problems.cc)
target_include_directories(sc_test_examples PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(sc_test_examples PUBLIC sc_ocp PRIVATE spatialchain_warnings)

# The default robot's problem sets (apps/problem_sets.h) as examples: a library of its own, so
# that sc_test_examples stays free of the robot formulation.
if(TARGET sc_apps)
  add_library(sc_test_chain_examples chain_examples.cc)
  target_link_libraries(sc_test_chain_examples PUBLIC sc_test_examples PRIVATE sc_apps
                        spatialchain_warnings)
endif()

# bench/ is configured after tests/: link the examples into sc_bench once it exists.
function(sc_link_examples_into_bench)
  if(TARGET sc_bench)
    target_link_libraries(sc_bench PRIVATE sc_test_examples)
    if(TARGET sc_test_generic_arm)
      target_link_libraries(sc_bench PRIVATE sc_test_generic_arm)
    endif()
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL sc_link_examples_into_bench)

sc_add_test(test_example_problems SOURCES test_example_problems.cc LIBS sc_test_examples)

# sc_test_backend_support: reference solves, agreement and KKT checks shared by the backend tests.
add_library(sc_test_backend_support backend_test_support.cc)
target_link_libraries(sc_test_backend_support PUBLIC sc_test_examples sc_solvers GTest::gtest
                      PRIVATE spatialchain_warnings)


# Time-domain MPC examples on the default robot (formulation/time_domain_problem.h).
add_library(sc_test_mpc_examples mpc_examples.cc)
target_link_libraries(sc_test_mpc_examples PUBLIC sc_test_examples sc_formulation
                      PRIVATE spatialchain_warnings)
target_compile_definitions(sc_test_mpc_examples PRIVATE SC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Generic N-joint arms on the default base (chain-length benchmark `chain/…` of sc_bench).
if(TARGET sc_compare)
  add_library(sc_test_generic_arm generic_arm.cc)
  target_link_libraries(sc_test_generic_arm PUBLIC sc_test_examples sc_formulation
                        PRIVATE sc_compare spatialchain_warnings)
  sc_add_test(test_generic_arm SOURCES test_generic_arm.cc
              LIBS sc_test_generic_arm sc_solvers sc_formulation)
endif()
