# sc_ocp: the generic stage-wise problem (what solvers/ may see).
add_library(sc_ocp
  src/so3.cc
  src/state_space.cc
  src/models.cc
  src/problem.cc)
target_include_directories(sc_ocp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sc_ocp PUBLIC Eigen3::Eigen PRIVATE spatialchain_warnings)

# sc_formulation: robots, shapes, the spatial chain.
add_library(sc_formulation
  src/shape.cc)
target_include_directories(sc_formulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sc_formulation PUBLIC sc_ocp PRIVATE spatialchain_warnings)
