find_package(orocos_kdl REQUIRED)
sc_add_test(test_state_space SOURCES test_state_space.cc LIBS sc_ocp)
sc_add_test(test_shape SOURCES test_shape.cc LIBS sc_formulation)
sc_add_test(test_robot_loader SOURCES test_robot_loader.cc LIBS sc_formulation)
sc_add_test(test_kinematics SOURCES test_kinematics.cc
            LIBS sc_formulation ${orocos_kdl_LIBRARIES} PkgConfig::URDFDOM)
if(TARGET test_kinematics)
  target_include_directories(test_kinematics PRIVATE ${orocos_kdl_INCLUDE_DIRS})
endif()
sc_add_test(test_chain_derivatives SOURCES test_chain_derivatives.cc LIBS sc_formulation)
# FCL is the reference for the exact point distances (test only). Its pkg-config flags carry
# -std=c++11, so only its include directories and libraries are used.
pkg_check_modules(FCL REQUIRED fcl)
sc_add_test(test_closest_point SOURCES test_closest_point.cc LIBS sc_formulation ${FCL_LINK_LIBRARIES})
if(TARGET test_closest_point)
  target_include_directories(test_closest_point PRIVATE ${FCL_INCLUDE_DIRS})
endif()
sc_add_test(test_numdiff_check SOURCES test_numdiff_check.cc LIBS sc_formulation)
sc_add_test(test_time_domain SOURCES test_time_domain.cc LIBS sc_formulation)
sc_count_allocations(test_time_domain)
sc_add_test(test_sphere_set SOURCES test_sphere_set.cc LIBS sc_formulation)
sc_add_test(test_stage_jacobian SOURCES test_stage_jacobian.cc LIBS sc_formulation)
sc_add_test(test_urdf_collision SOURCES test_urdf_collision.cc LIBS sc_formulation)
sc_add_test(test_panda SOURCES test_panda.cc LIBS sc_formulation)
# Sidecar-less defaults; the reach check solves with the default backend.
sc_add_test(test_robot_defaults SOURCES test_robot_defaults.cc LIBS sc_formulation sc_solvers)
# Hostile robot files: fuzzer finding, link and file-size caps (issue 18).
sc_add_test(test_hostile_robot SOURCES test_hostile_robot.cc LIBS sc_formulation)
