# apps/: three libraries and the CLI. Data flows one way (ARCHITECTURE):
#   sc_control  — the Controller interface, its implementations and the guides; sees only
#                 Observations (never the world: it does not link sc_sim);
#   sc_sim      — world, generators, scenarios, sensors, plant, ground truth, episodes,
#                 experiments (links sc_control to run controllers);
#   sc_compare  — backend comparison: problem sets, closed-loop problem snapshots;
#   spatialchain (cli/) — the commands only.
add_subdirectory(control)
add_subdirectory(sim)
add_subdirectory(compare)
add_subdirectory(cli)
# Report pages (spatialchain report) and the replay writer: reads files only.
add_subdirectory(report)
# Python bindings (`import spatialchain`, apps/python): pybind11 and Python 3 with NumPy are
# required while the option is on.
option(SPATIALCHAIN_BUILD_PYTHON "Build the Python module (pybind11) and its tests" ON)
if(SPATIALCHAIN_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# Everything above, for tests and benchmarks that use the whole closed loop.
add_library(sc_apps INTERFACE)
target_link_libraries(sc_apps INTERFACE sc_control sc_sim sc_compare)

# control/ never depends on sim/ (checked at configure time; tests/control checks includes).
get_target_property(SC_CONTROL_LINKS sc_control LINK_LIBRARIES)
if("sc_sim" IN_LIST SC_CONTROL_LINKS)
  message(FATAL_ERROR "sc_control must not link sc_sim")
endif()
