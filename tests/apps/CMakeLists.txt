sc_add_test(test_scenario SOURCES test_scenario.cc LIBS sc_apps)
sc_add_test(test_generators SOURCES test_generators.cc LIBS sc_apps)
sc_add_test(test_closed_loop SOURCES test_closed_loop.cc LIBS sc_apps)
sc_add_test(test_forest_episode SOURCES test_forest_episode.cc LIBS sc_apps)
sc_add_test(test_closed_loop_regression SOURCES test_closed_loop_regression.cc LIBS sc_apps)
sc_add_test(test_tool_guide SOURCES test_tool_guide.cc LIBS sc_apps)
sc_add_test(test_tool_guide_reference SOURCES test_tool_guide_reference.cc LIBS sc_apps)
sc_add_test(test_local_guide SOURCES test_local_guide.cc LIBS sc_apps)
sc_add_test(test_base_clearance SOURCES test_base_clearance.cc LIBS sc_apps)
sc_add_test(test_cloud_memory SOURCES test_cloud_memory.cc LIBS sc_control)
sc_add_test(test_statistics SOURCES test_statistics.cc LIBS sc_apps)
sc_add_test(test_ablation SOURCES test_ablation.cc LIBS sc_apps)
# Not under ASan (label "rrt"): OMPL pulls in ODE, whose dFree clashes with DSDP's under the
# sanitizer runtime ("free on address which was not malloc()-ed"); open defect, issue 12.
sc_add_test(test_rrt SOURCES test_rrt.cc LIBS sc_apps LABELS rrt)
sc_add_test(test_sensors SOURCES test_sensors.cc LIBS sc_apps)

# CLI smoke tests (label "unit" like the GoogleTest ones).
if(TARGET spatialchain)
  add_test(NAME cli_compare_closed_loop_json
           COMMAND $<TARGET_FILE:spatialchain> compare --problems closed-loop
                   --scenario ${PROJECT_SOURCE_DIR}/data/scenarios/demo_forest.yaml
                   --every 10 --snaps 3 --backends alddp,nlopt --json)
  set_tests_properties(cli_compare_closed_loop_json PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "\"problems\": 3")
  # The MPC baselines' time-domain problems, snapped from an slq-mpc / coupled-mpc run.
  add_test(NAME cli_compare_mpc_problems
           COMMAND $<TARGET_FILE:spatialchain> compare --problems mpc --every 10 --snaps 2
                   --backends alddp,ipopt --repeats 1 --json)
  set_tests_properties(cli_compare_mpc_problems PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "\"problems\": 2")
  add_test(NAME cli_compare_coupled_mpc_problems
           COMMAND $<TARGET_FILE:spatialchain> compare --problems closed-loop
                   --controller coupled-mpc --every 10 --snaps 1 --backends ipopt --repeats 1
                   --json)
  set_tests_properties(cli_compare_coupled_mpc_problems PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "\"problems\": 1")
  add_test(NAME cli_compare_unsnappable_controller
           COMMAND $<TARGET_FILE:spatialchain> compare --problems closed-loop --controller neo)
  set_tests_properties(cli_compare_unsnappable_controller PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "controller must be one of spatial-chain, slq-mpc")
  add_test(NAME cli_simulate_forest_pair
           COMMAND $<TARGET_FILE:spatialchain> simulate
                   --scenario ${PROJECT_SOURCE_DIR}/data/scenarios/forest_d04.yaml
                   --pair 1 --seed 1003 --max-steps 20)
  set_tests_properties(cli_simulate_forest_pair PROPERTIES LABELS unit)
  # The lidar in the closed loop (occlusion, noise, dropout): 40 ticks run and see the forest.
  add_test(NAME cli_simulate_lidar_forest
           COMMAND $<TARGET_FILE:spatialchain> simulate
                   --scenario ${PROJECT_SOURCE_DIR}/tests/data/lidar_forest.yaml --max-steps 40)
  set_tests_properties(cli_simulate_lidar_forest PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "step limit.*contact no.*steps 40 ")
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
  # --set changes scenario keys; the scenario's own validation names a wrong key and the override.
  add_test(NAME cli_simulate_set_overrides
           COMMAND $<TARGET_FILE:spatialchain> simulate
                   --scenario ${PROJECT_SOURCE_DIR}/data/scenarios/forest_d04.yaml --max-steps 3
                   --set controller.collision_form=faces --set controller.id=neo)
  set_tests_properties(cli_simulate_set_overrides PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "with neo \\(alddp\\): step limit")
  add_test(NAME cli_simulate_set_unknown_key
           COMMAND $<TARGET_FILE:spatialchain> simulate
                   --scenario ${PROJECT_SOURCE_DIR}/data/scenarios/forest_d04.yaml
                   --set controller.colision=faces)
  set_tests_properties(cli_simulate_set_unknown_key PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION
                       "controller\\.colision: unknown key.*with overrides controller\\.colision=faces")
endif()
sc_add_test(test_harness SOURCES test_harness.cc LIBS sc_apps)
sc_add_test(test_moving_obstacles SOURCES test_moving_obstacles.cc LIBS sc_apps)

sc_add_test(test_ground_truth SOURCES test_ground_truth.cc LIBS sc_apps)

# `spatialchain audit` (label "unit"): a hand-written log that crosses a thin board, JSON out;
# a bad CSV names file, line and column and exits with code 2.
if(TARGET spatialchain)
  add_test(NAME cli_audit_board_json
           COMMAND $<TARGET_FILE:spatialchain> audit
                   --scenario ${PROJECT_SOURCE_DIR}/tests/data/audit_board.yaml
                   --steps ${PROJECT_SOURCE_DIR}/tests/data/audit_board_steps.csv --json)
  set_tests_properties(cli_audit_board_json PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "\"kind\": \"obstacle\",[^}]*\"obstacle\": \"board\"")
  add_test(NAME cli_audit_board_text
           COMMAND $<TARGET_FILE:spatialchain> audit
                   --scenario ${PROJECT_SOURCE_DIR}/tests/data/audit_board.yaml
                   --steps ${PROJECT_SOURCE_DIR}/tests/data/audit_board_steps.csv)
  set_tests_properties(cli_audit_board_text PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "contact t=0\\.0[0-9]+ s  obstacle  base_link")
  add_test(NAME cli_audit_bad_csv_message
           COMMAND $<TARGET_FILE:spatialchain> audit
                   --scenario ${PROJECT_SOURCE_DIR}/tests/data/audit_board.yaml
                   --steps ${PROJECT_SOURCE_DIR}/tests/data/audit_bad_steps.csv)
  set_tests_properties(cli_audit_bad_csv_message PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "audit_bad_steps\\.csv:3:10: column y: 'zero'")
  add_test(NAME cli_audit_bad_csv_exit_code
           COMMAND sh -c "\"$0\" audit --scenario \"$1\" --steps \"$2\"; test $? -eq 2"
                   $<TARGET_FILE:spatialchain>
                   ${PROJECT_SOURCE_DIR}/tests/data/audit_board.yaml
                   ${PROJECT_SOURCE_DIR}/tests/data/audit_bad_steps.csv)
  set_tests_properties(cli_audit_bad_csv_exit_code PROPERTIES LABELS unit)
endif()
sc_add_test(test_neo SOURCES test_neo.cc LIBS sc_apps)
sc_add_test(test_region_safety SOURCES test_region_safety.cc LIBS sc_apps)
sc_add_test(test_obstacle_tracker SOURCES test_obstacle_tracker.cc LIBS sc_apps)
sc_add_test(test_mpc_controllers SOURCES test_mpc_controllers.cc LIBS sc_apps)
# `inspect --spheres`: both MPC sphere sets of the default robot.
if(TARGET spatialchain)
  add_test(NAME cli_inspect_spheres
           COMMAND $<TARGET_FILE:spatialchain> inspect
                   --robot ${PROJECT_SOURCE_DIR}/data/robots/gen3_mobile.urdf --spheres)
  set_tests_properties(cli_inspect_spheres PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "sphere set ocs2 \\([0-9]+ spheres\\).*sphere set rough")
endif()
# Both MPC baselines through `experiment --controllers` (5 ticks each of one multifaceted seed).
if(TARGET spatialchain)
  add_test(NAME cli_experiment_mpc_controllers
           COMMAND $<TARGET_FILE:spatialchain> experiment --protocol multifaceted
                   --controllers slq-mpc,coupled-mpc --backends ipopt --reps 1 --max-steps 5
                   --out ${CMAKE_CURRENT_BINARY_DIR}/experiment_mpc)
  set_tests_properties(cli_experiment_mpc_controllers PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "slq-mpc \\(ipopt\\).*coupled-mpc \\(ipopt\\)")
endif()
sc_add_test(test_panda_forest SOURCES test_panda_forest.cc LIBS sc_apps)

# Any arm on any base (issue 11): inspect shows the defaults of a sidecar-less URDF and the
# sources of the second robot's settings; experiment --robot runs the protocol with it.
if(TARGET spatialchain)
  add_test(NAME cli_inspect_sidecar_less_defaults
           COMMAND $<TARGET_FILE:spatialchain> inspect
                   --robot ${PROJECT_SOURCE_DIR}/data/robots/gen3_mobile.urdf --sidecar none)
  set_tests_properties(cli_inspect_sidecar_less_defaults PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "base.velocity_limits +0.5, 0.5, 1 +\\[default")
  add_test(NAME cli_inspect_panda_sources
           COMMAND $<TARGET_FILE:spatialchain> inspect --json
                   --robot ${PROJECT_SOURCE_DIR}/data/robots/panda_mobile.urdf)
  set_tests_properties(cli_inspect_panda_sources PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "\"source\": \"[^\"]*panda_mobile.sidecar.yaml\"")
  add_test(NAME cli_experiment_robot_override
           COMMAND $<TARGET_FILE:spatialchain> experiment --protocol forest --densities 0.7
                   --reps 1 --max-steps 10 --json --out ${CMAKE_CURRENT_BINARY_DIR}/exp_robot
                   --robot ${PROJECT_SOURCE_DIR}/data/robots/panda_mobile.urdf)
  set_tests_properties(cli_experiment_robot_override PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "\"episodes\": 3")
  add_test(NAME cli_experiment_sidecar_needs_robot
           COMMAND $<TARGET_FILE:spatialchain> experiment --protocol forest --sidecar none)
  set_tests_properties(cli_experiment_sidecar_needs_robot PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "needs a robot")
endif()

# `ablate` / `merge` on the command line and the Slurm script with a stand-in sbatch.
if(TARGET spatialchain)
  # Every shipped ablation grid runs: each cell of data/ablations/design.yaml starts its
  # episodes (3 ticks each; no cell's override is refused by the scenario validation).
  add_test(NAME cli_ablate_shipped_design_runs
           COMMAND bash -c "rm -rf \"$1\" && \"$0\" ablate --grid data/ablations/design.yaml --reps 1 --max-steps 3 --no-timing --out \"$1\""
                   $<TARGET_FILE:spatialchain> ${CMAKE_CURRENT_BINARY_DIR}/ablate_design
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_ablate_shipped_design_runs PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "70 runs, 0 already in .* 70 ran \\(0 refused episodes\\)")
  # The Coupled-MPC protocol grid (issue #13, sharded runs): both cells start their episodes.
  add_test(NAME cli_ablate_shipped_coupled_mpc_runs
           COMMAND bash -c "rm -rf \"$1\" && \"$0\" ablate --grid data/ablations/coupled_mpc.yaml --reps 1 --max-steps 2 --no-timing --out \"$1\""
                   $<TARGET_FILE:spatialchain> ${CMAKE_CURRENT_BINARY_DIR}/ablate_coupled_mpc
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_ablate_shipped_coupled_mpc_runs PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "14 runs, 0 already in .* 14 ran \\(0 refused episodes\\)")
  add_test(NAME cli_ablate_shards_merge_slurm
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ablate_cli_test.sh $<TARGET_FILE:spatialchain>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/ablate_cli)
  set_tests_properties(cli_ablate_shards_merge_slurm PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "ablate CLI ok")
endif()
# Size caps of scenarios and generators (issue 18).
sc_add_test(test_size_caps SOURCES test_size_caps.cc LIBS sc_apps)

# Allocations of a warmed-up control step (issue #16): sees the controller's private test hooks
# and wraps malloc.
sc_add_test(test_step_allocations SOURCES test_step_allocations.cc LIBS sc_apps)
if(TARGET test_step_allocations)
  target_include_directories(test_step_allocations PRIVATE ${PROJECT_SOURCE_DIR}/apps/control/src)
endif()
sc_count_allocations(test_step_allocations)
