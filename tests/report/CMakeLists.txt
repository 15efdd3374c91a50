if(NOT TARGET sc_report)
  return()
endif()
add_library(sc_report_fixture STATIC report_fixture.cc)
target_include_directories(sc_report_fixture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sc_report_fixture PUBLIC sc_report PRIVATE nlohmann_json::nlohmann_json
                      fmt::fmt spatialchain_warnings)

sc_add_test(test_report SOURCES test_replay.cc test_report_pages.cc test_ablation_page.cc
            LIBS sc_report_fixture nlohmann_json::nlohmann_json)
# The internal helpers (base64, CSV, embedded assets) are tested too.
if(TARGET test_report)
  target_include_directories(test_report PRIVATE ${PROJECT_SOURCE_DIR}/apps/report/src)
  target_link_libraries(test_report PRIVATE sc_report)
endif()

# Browser test: headless Chromium loads an episode and an experiment page from disk (label
# "browser": the release suite runs it, the ASan run does not).
add_executable(report_fixture make_fixture.cc)
target_link_libraries(report_fixture PRIVATE sc_report_fixture spatialchain_warnings)
set(SC_REPORT_CLI "")
if(TARGET spatialchain)
  set(SC_REPORT_CLI $<TARGET_FILE:spatialchain>)
endif()
add_test(NAME report_browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE:report_fixture>
                 ${CMAKE_CURRENT_BINARY_DIR}/browser ${SC_REPORT_CLI})
set_tests_properties(report_browser PROPERTIES LABELS browser TIMEOUT 900)

sc_add_test(test_replay_robot SOURCES test_replay_robot.cc LIBS sc_report_robot)

# The command's error for a folder that is neither kind (exit code 2, message naming it).
if(TARGET spatialchain)
  add_test(NAME cli_report_not_a_folder
           COMMAND $<TARGET_FILE:spatialchain> report ${CMAKE_CURRENT_BINARY_DIR}/no_such_folder)
  set_tests_properties(cli_report_not_a_folder PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "no_such_folder: not a folder")
endif()
