# sc_statistics: intervals and paired tests shared by sc_sim and sc_report (no other
# dependency, so that neither needs the other for them).
add_library(sc_statistics src/statistics.cc)
target_include_directories(sc_statistics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sc_statistics PRIVATE spatialchain_warnings)

file(GLOB SC_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(REMOVE_ITEM SC_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/statistics.cc)
add_library(sc_sim ${SC_SIM_SOURCES})
target_include_directories(sc_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(sc_sim PRIVATE SC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(embree 3 REQUIRED)  # ray casting of the lidar / depth-camera sensors
target_link_libraries(sc_sim PUBLIC sc_control sc_statistics sc_report_robot sc_formulation
                      nlohmann_json::nlohmann_json fmt::fmt
                      PRIVATE yaml-cpp embree spatialchain_warnings)
