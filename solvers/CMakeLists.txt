# sc_solvers: backends of the generic stage-wise problem. Sees sc_ocp only (no robots, no
# regions). Each backend is compiled in when its source exists and its library is found;
# otherwise MakeSolver() returns a stand-in whose available() is false.
add_library(sc_solvers src/solver.cc src/backend_options.cc)
target_include_directories(sc_solvers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sc_solvers PUBLIC sc_ocp PRIVATE spatialchain_warnings)

set(_src ${CMAKE_CURRENT_SOURCE_DIR}/src)

if(EXISTS ${_src}/alddp_solver.cc)
  target_sources(sc_solvers PRIVATE ${_src}/alddp_solver.cc ${_src}/alddp_box_qp.cc
                                 ${_src}/alddp_polish.cc)
  target_compile_definitions(sc_solvers PRIVATE SC_WITH_ALDDP)
endif()

pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
if(IPOPT_FOUND AND EXISTS ${_src}/ipopt_solver.cc)
  target_sources(sc_solvers PRIVATE ${_src}/ipopt_solver.cc ${_src}/ipopt_transcription.cc)
  target_compile_definitions(sc_solvers PRIVATE SC_WITH_IPOPT)
  target_link_libraries(sc_solvers PRIVATE PkgConfig::IPOPT)
endif()

find_package(Ceres QUIET)
if(Ceres_FOUND AND EXISTS ${_src}/ceres_solver.cc)
  target_sources(sc_solvers PRIVATE ${_src}/ceres_solver.cc ${_src}/ceres_residuals.cc)
  target_compile_definitions(sc_solvers PRIVATE SC_WITH_CERES)
  target_link_libraries(sc_solvers PRIVATE Ceres::ceres)
endif()

find_package(NLopt QUIET)
if(NLopt_FOUND AND EXISTS ${_src}/nlopt_solver.cc)
  target_sources(sc_solvers PRIVATE ${_src}/nlopt_solver.cc ${_src}/nlopt_problem.cc)
  target_compile_definitions(sc_solvers PRIVATE SC_WITH_NLOPT)
  target_link_libraries(sc_solvers PRIVATE NLopt::nlopt)
endif()

# sc_qp: dense convex QPs (Goldfarb–Idnani dual active set), Eigen only; used by the NEO baseline.
add_library(sc_qp src/qp.cc src/goldfarb_idnani.cc)
target_include_directories(sc_qp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sc_qp PUBLIC Eigen3::Eigen PRIVATE spatialchain_warnings)
