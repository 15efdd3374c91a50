file(GLOB SC_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(sc_control ${SC_CONTROL_SOURCES})
target_include_directories(sc_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The RRT baseline: OMPL (planner), private to src/. Its validity checker uses the URDF
# collision geometry of sc_formulation (FCL private there), as the ground truth does.
find_package(ompl REQUIRED CONFIG)
# Only libompl itself: the Debian config also lists Boost/ODE development libraries that OMPL's
# shared library already links (and that need not be installed).
find_library(SC_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIRS} REQUIRED)
target_include_directories(sc_control SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
target_link_libraries(sc_control PUBLIC sc_formulation sc_solvers sc_qp sc_sos sc_regions
                      PRIVATE ${SC_OMPL_LIBRARY} spatialchain_warnings)
