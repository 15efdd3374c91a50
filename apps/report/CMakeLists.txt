# sc_report: `spatialchain report` pages and the replay.json / rows.json writers. Reads files
# only (no simulator); the page templates in assets/ are compiled into the library.
file(GLOB SC_REPORT_ASSETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/*)
set(SC_REPORT_ASSETS_CC ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cc)
string(REPLACE ";" "|" SC_REPORT_ASSET_LIST "${SC_REPORT_ASSETS}")
add_custom_command(
  OUTPUT ${SC_REPORT_ASSETS_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SC_REPORT_ASSETS_CC} "-DASSETS=${SC_REPORT_ASSET_LIST}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${SC_REPORT_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  COMMENT "Embedding the report page assets" VERBATIM)

file(GLOB SC_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(sc_report ${SC_REPORT_SOURCES} ${SC_REPORT_ASSETS_CC})
target_include_directories(sc_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sc_report PUBLIC sc_statistics PRIVATE nlohmann_json::nlohmann_json fmt::fmt
                      spatialchain_warnings)

# The robot side of the replay from a RobotModel (formulation only; no simulator).
add_library(sc_report_robot robot/replay_robot.cc)
target_link_libraries(sc_report_robot PUBLIC sc_report sc_formulation PRIVATE spatialchain_warnings)

# `spatialchain report` (apps/cli/cmd_report.cc) is compiled into the CLI, which is defined
# before this folder is added.
if(TARGET spatialchain)
  target_link_libraries(spatialchain PRIVATE sc_report)
endif()
