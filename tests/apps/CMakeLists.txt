sc_add_test(test_scenario SOURCES test_scenario.cc LIBS sc_apps)
sc_add_test(test_generators SOURCES test_generators.cc LIBS sc_apps)
sc_add_test(test_closed_loop SOURCES test_closed_loop.cc LIBS sc_apps)
sc_add_test(test_forest_episode SOURCES test_forest_episode.cc LIBS sc_apps)
sc_add_test(test_closed_loop_regression SOURCES test_closed_loop_regression.cc LIBS sc_apps)
sc_add_test(test_tool_guide SOURCES test_tool_guide.cc LIBS sc_apps)
sc_add_test(test_local_guide SOURCES test_local_guide.cc LIBS sc_apps)
sc_add_test(test_statistics SOURCES test_statistics.cc LIBS sc_apps)

# CLI smoke tests (label "unit" like the GoogleTest ones).
if(TARGET spatialchain)
  add_test(NAME cli_compare_closed_loop_json
           COMMAND $<TARGET_FILE:spatialchain> compare --problems closed-loop
                   --scenario ${PROJECT_SOURCE_DIR}/data/scenarios/demo_forest.yaml
                   --every 10 --snaps 3 --backends alddp,nlopt --json)
  set_tests_properties(cli_compare_closed_loop_json PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "\"problems\": 3")
  add_test(NAME cli_simulate_forest_pair
           COMMAND $<TARGET_FILE:spatialchain> simulate
                   --scenario ${PROJECT_SOURCE_DIR}/data/scenarios/forest_d04.yaml
                   --pair 1 --seed 1003 --max-steps 20)
  set_tests_properties(cli_simulate_forest_pair PROPERTIES LABELS unit)
  # demo_forest has no forest generator: --pair is refused.
  add_test(NAME cli_simulate_pair_without_forest_fails
           COMMAND $<TARGET_FILE:spatialchain> simulate
                   --scenario ${PROJECT_SOURCE_DIR}/data/scenarios/demo_forest.yaml --pair 1)
  set_tests_properties(cli_simulate_pair_without_forest_fails PROPERTIES LABELS unit WILL_FAIL TRUE)
  # ... and says why (the same command, matched on its output).
  add_test(NAME cli_simulate_pair_without_forest_message
           COMMAND $<TARGET_FILE:spatialchain> simulate
                   --scenario ${PROJECT_SOURCE_DIR}/data/scenarios/demo_forest.yaml --pair 1)
  set_tests_properties(cli_simulate_pair_without_forest_message PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "no world\\.forest generator")
endif()
sc_add_test(test_harness SOURCES test_harness.cc LIBS sc_apps)
sc_add_test(test_neo SOURCES test_neo.cc LIBS sc_apps)
