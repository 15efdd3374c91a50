# sc_ocp: the generic stage-wise problem (all that solvers/ may see).
add_library(sc_ocp
  src/so3.cc
  src/state_space.cc
  src/models.cc
  src/problem.cc
  src/numdiff_check.cc)
target_include_directories(sc_ocp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sc_ocp PUBLIC Eigen3::Eigen PRIVATE spatialchain_warnings)

# sc_formulation: robots, shapes, the spatial chain. Knows no solver, region or scenario.
add_library(sc_formulation
  src/pose.cc
  src/shape.cc
  src/robot_model.cc
  src/robot_loader.cc
  src/kinematics.cc
  src/spatial_chain.cc
  src/closest_point.cc
  src/whole_body_kinematics.cc
  src/sphere_set.cc
  src/time_domain_dynamics.cc
  src/time_domain_residuals.cc
  src/sphere_plane_constraint.cc
  src/relaxed_barrier.cc
  src/time_domain_problem.cc
  src/stage_jacobian.cc
  src/manipulability.cc
  src/urdf_collision.cc)
target_include_directories(sc_formulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# FCL: exact distances of the URDF collision geometry (urdf_collision.cc only; no public header
# includes it).
pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)
target_link_libraries(sc_formulation PUBLIC sc_ocp
                      PRIVATE PkgConfig::URDFDOM PkgConfig::FCL yaml-cpp spatialchain_warnings)
