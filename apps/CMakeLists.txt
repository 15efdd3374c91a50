# sc_apps: the wiring (controller loop, simulator, scenarios, experiments) — see apps/src.
file(GLOB SC_APPS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(sc_apps ${SC_APPS_SOURCES})
target_include_directories(sc_apps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(sc_apps PRIVATE SC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sc_apps PUBLIC sc_formulation nlohmann_json::nlohmann_json
                      fmt::fmt PRIVATE yaml-cpp spatialchain_warnings)
foreach(lib sc_solvers sc_sos sc_regions)
  if(TARGET ${lib})
    target_link_libraries(sc_apps PUBLIC ${lib})
  endif()
endforeach()

pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)
target_link_libraries(sc_apps PRIVATE PkgConfig::FCL)

# The CLI: every apps/cli/cmd_*.cc registers one subcommand.
file(GLOB SC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
# Commands of modules left out of this build tree (SC_SKIP_DIRS) are left out too.
if(NOT TARGET sc_regions)
  list(FILTER SC_CLI_SOURCES EXCLUDE REGEX "cmd_region\\.cc$")
endif()
if(NOT TARGET sc_sos)
  list(FILTER SC_CLI_SOURCES EXCLUDE REGEX "cmd_alpha\\.cc$")
endif()
add_executable(spatialchain ${SC_CLI_SOURCES})
target_link_libraries(spatialchain PRIVATE sc_apps CLI11::CLI11 spatialchain_warnings)
target_compile_definitions(spatialchain PRIVATE SC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Report pages (spatialchain report) and the replay writer: reads files only.
add_subdirectory(report)
