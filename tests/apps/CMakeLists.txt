sc_add_test(test_scenario SOURCES test_scenario.cc LIBS sc_apps)
sc_add_test(test_generators SOURCES test_generators.cc LIBS sc_apps)
sc_add_test(test_closed_loop SOURCES test_closed_loop.cc LIBS sc_apps)
