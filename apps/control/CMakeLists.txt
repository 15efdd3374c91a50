file(GLOB SC_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(sc_control ${SC_CONTROL_SOURCES})
target_include_directories(sc_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sc_control PUBLIC sc_formulation sc_solvers sc_qp sc_sos sc_regions
                      PRIVATE spatialchain_warnings)
