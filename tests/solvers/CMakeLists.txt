# Backend tests: one sc_add_test per file.
sc_add_test(test_solver_interface SOURCES test_solver_interface.cc LIBS sc_solvers sc_test_examples)
sc_add_test(test_alddp SOURCES test_alddp.cc LIBS sc_solvers sc_test_examples)
sc_add_test(test_solver_reuse SOURCES test_solver_reuse.cc LIBS sc_solvers sc_test_examples)
set(_sc_all_backends_libs sc_solvers sc_test_examples sc_test_backend_support
                           sc_test_mpc_examples)
if(TARGET sc_test_chain_examples)
  list(APPEND _sc_all_backends_libs sc_test_chain_examples)
endif()
sc_add_test(test_all_backends SOURCES test_all_backends.cc LIBS ${_sc_all_backends_libs})
if(TARGET test_all_backends)
  target_compile_definitions(test_all_backends PRIVATE SC_WITH_MPC_EXAMPLES)
endif()
sc_add_test(test_mpc_loop SOURCES test_mpc_loop.cc LIBS sc_solvers sc_test_mpc_examples)
if(TARGET sc_test_chain_examples AND TARGET test_all_backends)
  target_compile_definitions(test_all_backends PRIVATE SC_WITH_CHAIN_EXAMPLES)
endif()

# test_alddp counts allocations: it sees the backend's private test hooks and wraps malloc so
# that Eigen's allocations are counted too.
if(TARGET test_alddp)
  target_include_directories(test_alddp PRIVATE ${PROJECT_SOURCE_DIR}/solvers/src)
endif()
sc_count_allocations(test_alddp)

# Ipopt, Ceres and NLopt backends: built when sc_solvers has them. The tests also check the
# backends' private transcriptions (solvers/src) against finite differences.
get_target_property(_sc_solver_defs sc_solvers COMPILE_DEFINITIONS)
if("SC_WITH_IPOPT" IN_LIST _sc_solver_defs)
  sc_add_test(test_ipopt SOURCES test_ipopt.cc LIBS sc_solvers sc_test_backend_support)
  if(TARGET sc_test_chain_examples AND TARGET test_ipopt)
    target_link_libraries(test_ipopt PRIVATE sc_test_chain_examples)
    target_compile_definitions(test_ipopt PRIVATE SC_WITH_CHAIN_EXAMPLES)
  endif()
endif()
if("SC_WITH_CERES" IN_LIST _sc_solver_defs)
  sc_add_test(test_ceres SOURCES test_ceres.cc LIBS sc_solvers sc_test_backend_support
              sc_test_mpc_examples)
endif()
if("SC_WITH_NLOPT" IN_LIST _sc_solver_defs)
  sc_add_test(test_nlopt SOURCES test_nlopt.cc LIBS sc_solvers sc_test_backend_support)
endif()
foreach(_t test_ipopt test_ceres test_nlopt)
  if(TARGET ${_t})
    target_include_directories(${_t} PRIVATE ${PROJECT_SOURCE_DIR}/solvers/src)
  endif()
endforeach()

# The QP solver against Ipopt (the oracle; linked into the test only).
pkg_check_modules(IPOPT_ORACLE REQUIRED IMPORTED_TARGET ipopt)
sc_add_test(test_qp SOURCES test_qp.cc LIBS sc_qp PkgConfig::IPOPT_ORACLE)
sc_count_allocations(test_qp)  # repeated solves allocate nothing
if(TARGET test_qp)
  if(SPATIALCHAIN_SANITIZE)
    target_compile_definitions(test_qp PRIVATE SC_SANITIZE)
  endif()
endif()
