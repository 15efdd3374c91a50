# The CLI: every cmd_*.cc registers one subcommand; the headers here are CLI-only.
file(GLOB SC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(spatialchain ${SC_CLI_SOURCES})
target_include_directories(spatialchain PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spatialchain PRIVATE sc_control sc_sim sc_compare sc_gradcheck CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt spatialchain_warnings)
target_compile_definitions(spatialchain PRIVATE SC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The binary stays at build/<preset>/apps/spatialchain (README, scripts).
set_target_properties(spatialchain PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/apps)
