file(GLOB SC_COMPARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(sc_compare ${SC_COMPARE_SOURCES})
target_include_directories(sc_compare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sc_compare PUBLIC sc_sim sc_solvers sc_sos sc_formulation fmt::fmt
                      PRIVATE spatialchain_warnings)
