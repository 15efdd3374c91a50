# The exit-code rule of every command (README "CLI reference", apps/cli/command.h): 0 success,
# 1 run-time failure, 2 bad input. Table-driven: for each command a bad option value, an unknown
# option, a missing file and a file with bad content, each exiting 2 with a message naming
# what is wrong (tests/cli/run_exit_code.cmake). Every case fails before any real work starts.
if(TARGET spatialchain)
  set(_ec_runner ${CMAKE_CURRENT_LIST_DIR}/cli/run_exit_code.cmake)
  # sc_exit_code_test(NAME RC STDERR-REGEX ARG...); STDOUT regex in _ec_stdout (default none).
  function(sc_exit_code_test name rc stderr)
    add_test(NAME cli_exit_${name}
             COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:spatialchain> "-DARGS=${ARGN}"
                     -DEXPECT_RC=${rc} "-DEXPECT_STDERR=${stderr}" "-DEXPECT_STDOUT=${_ec_stdout}"
                     -P ${_ec_runner}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli_exit_${name} PROPERTIES LABELS cli TIMEOUT 150)
  endfunction()
  set(_d tests/data)
  set(_pose 0,0,0,0,0,0,1)
  set(_seg 0,0,0,1,0,0)

  sc_exit_code_test(version 0 "" --version)
  sc_exit_code_test(help 0 "" simulate --help)
  sc_exit_code_test(no_command 2 "A subcommand is required")
  sc_exit_code_test(unknown_command 2 "" nope)

  # command | bad value | unknown option | missing file | bad content
  sc_exit_code_test(ablate_bad_value 2 "shard must be K/N" ablate
                    --grid data/ablations/design.yaml --shard 4/3 --out ${PROJECT_BINARY_DIR}/cli_exit_ablate)
  sc_exit_code_test(ablate_unknown 2 "--nope" ablate --grid data/ablations/design.yaml --nope
                    --out ${PROJECT_BINARY_DIR}/cli_exit_ablate)
  sc_exit_code_test(ablate_missing 2 "no_such.yaml: cannot read the grid file" ablate
                    --grid no_such.yaml --out ${PROJECT_BINARY_DIR}/cli_exit_ablate)
  sc_exit_code_test(ablate_bad_file 2 "bad_grid.yaml: cels: unknown key" ablate
                    --grid ${_d}/bad_grid.yaml --out ${PROJECT_BINARY_DIR}/cli_exit_ablate)

  sc_exit_code_test(merge_bad_value 2 "--out" merge ${_d}/bad_run --out)
  sc_exit_code_test(merge_unknown 2 "--nope" merge ${_d}/bad_run --nope
                    --out ${PROJECT_BINARY_DIR}/cli_exit_merge)
  sc_exit_code_test(merge_missing 2 "no_such_dir: no grid.json" merge no_such_dir
                    --out ${PROJECT_BINARY_DIR}/cli_exit_merge)
  sc_exit_code_test(merge_bad_file 2 "bad_run/grid.json: not the grid record" merge ${_d}/bad_run
                    --out ${PROJECT_BINARY_DIR}/cli_exit_merge)

  sc_exit_code_test(alpha_bad_value 2 "--shape" alpha --shape sphere:-1 --pose ${_pose}
                    --region ${_d}/bad_region.json)
  sc_exit_code_test(alpha_unknown 2 "--nope" alpha --shape sphere:0.1 --pose ${_pose}
                    --region ${_d}/bad_region.json --nope)
  sc_exit_code_test(alpha_missing 2 "no_such.json" alpha --shape sphere:0.1 --pose ${_pose}
                    --region no_such.json)
  sc_exit_code_test(alpha_bad_file 2 "bad_region.json: expected as many entries in b" alpha
                    --shape sphere:0.1 --pose ${_pose} --region ${_d}/bad_region.json)

  sc_exit_code_test(audit_bad_value 2 "--seed" audit --scenario ${_d}/audit_board.yaml
                    --steps ${_d}/audit_board_steps.csv --seed x)
  sc_exit_code_test(audit_unknown 2 "--nope" audit --scenario ${_d}/audit_board.yaml
                    --steps ${_d}/audit_board_steps.csv --nope)
  sc_exit_code_test(audit_missing 2 "no_such.csv" audit --scenario ${_d}/audit_board.yaml
                    --steps no_such.csv)
  sc_exit_code_test(audit_bad_file 2 "audit_bad_steps.csv:3:10: column y" audit
                    --scenario ${_d}/audit_board.yaml --steps ${_d}/audit_bad_steps.csv)

  foreach(cmd bench compare)
    sc_exit_code_test(${cmd}_bad_value 2 "--repeats" ${cmd} --repeats 0)
    sc_exit_code_test(${cmd}_unknown 2 "--nope" ${cmd} --nope)
    sc_exit_code_test(${cmd}_missing 2 "no_such.urdf" ${cmd} --robot no_such.urdf)
    sc_exit_code_test(${cmd}_bad_file 2 "malformed.urdf: malformed URDF" ${cmd}
                      --robot ${_d}/malformed.urdf)
  endforeach()
  # --problems all: every named set (default 5 + collision 3), as the help says.
  set(_ec_stdout "8 problems")
  sc_exit_code_test(compare_all_sets 0 "" compare --problems all --backends alddp --repeats 1)
  set(_ec_stdout "")
  sc_exit_code_test(compare_unknown_set 2 "unknown problem set 'nope' \\(known: default, collision, all\\)"
                    compare --problems nope)

  sc_exit_code_test(demo_bad_value 2 "--max-iterations" demo --max-iterations -3)
  sc_exit_code_test(demo_unknown 2 "--nope" demo --nope)
  sc_exit_code_test(demo_missing 2 "no_such.yaml" demo --scenario no_such.yaml)
  sc_exit_code_test(demo_bad_file 2 "huge_forest.yaml: world.forest.density: .*kMaxWorldBoxes" demo
                    --scenario ${_d}/huge_forest.yaml)

  sc_exit_code_test(experiment_bad_value 2 "protocol must be" experiment --protocol nope)
  sc_exit_code_test(experiment_unknown 2 "--nope" experiment --nope)
  sc_exit_code_test(experiment_missing 2 "no_such_dir/forest_d04.yaml" experiment
                    --scenarios no_such_dir --reps 1)
  sc_exit_code_test(experiment_bad_file 2 "malformed.urdf: malformed URDF" experiment
                    --robot ${_d}/malformed.urdf --reps 1)

  sc_exit_code_test(gradcheck_bad_value 2 "--samples" gradcheck --samples 0)
  sc_exit_code_test(gradcheck_unknown 2 "--nope" gradcheck --nope)
  sc_exit_code_test(gradcheck_missing 2 "no_such.yaml" gradcheck --scenario no_such.yaml)
  sc_exit_code_test(gradcheck_bad_file 2 "huge_forest.yaml: world.forest.density" gradcheck
                    --scenario ${_d}/huge_forest.yaml)

  sc_exit_code_test(inspect_bad_value 2 "--config: configuration: expected 7" inspect
                    --robot ${_d}/test_arm.urdf --config 1,2)
  sc_exit_code_test(inspect_unknown 2 "--nope" inspect --robot ${_d}/test_arm.urdf --nope)
  sc_exit_code_test(inspect_missing 2 "no_such.urdf" inspect --robot no_such.urdf)
  sc_exit_code_test(inspect_bad_file 2 "malformed.urdf: malformed URDF" inspect
                    --robot ${_d}/malformed.urdf)

  sc_exit_code_test(region_bad_value 2 "--segment: expected 6" region
                    --cloud ${_d}/huge_header.pcd --segment 1,2)
  sc_exit_code_test(region_unknown 2 "--nope" region --cloud ${_d}/cloud_with_nan.pcd
                    --segment ${_seg} --nope)
  sc_exit_code_test(region_missing 2 "no_such.pcd: cannot open" region --cloud no_such.pcd
                    --segment ${_seg})
  # The cloud size cap: a header claiming 1e12 points over one line of data.
  sc_exit_code_test(region_bad_file 2 "huge_header.pcd:7: expected WIDTH <= 10000000 .kMaxCloudPoints"
                    region --cloud ${_d}/huge_header.pcd --segment ${_seg})

  sc_exit_code_test(report_bad_value 2 "--js-dir" report --js-dir)
  sc_exit_code_test(report_unknown 2 "--nope" report ${_d} --nope)
  sc_exit_code_test(report_missing 2 "no_such_dir: not a folder" report no_such_dir)
  sc_exit_code_test(report_bad_file 2 "episodes.csv: no column 'contact'" report
                    ${_d}/bad_experiment --out ${PROJECT_BINARY_DIR}/cli_exit_report.html)

  sc_exit_code_test(simulate_bad_value 2 "--density" simulate --scenario ${_d}/huge_forest.yaml
                    --density -1)
  sc_exit_code_test(simulate_unknown 2 "--nope" simulate --scenario ${_d}/huge_forest.yaml --nope)
  sc_exit_code_test(simulate_missing 2 "no_such.yaml: cannot open" simulate --scenario no_such.yaml)
  # The forest size cap: 1e6 cubes per m² over 20 × 10 m.
  sc_exit_code_test(simulate_bad_file 2 "huge_forest.yaml: world.forest.density: .*2e\\+08 cubes"
                    simulate --scenario ${_d}/huge_forest.yaml)

  # Run-time failure: no region can be built around a segment inside an obstacle: exit code 1.
  sc_exit_code_test(region_runtime_failure 1 "no region" region --obstacles
                    ${_d}/region_blocked.json --segment ${_seg})

  # Non-finite points: a warning with the count, and the count in --json (exit code 0).
  set(_ec_stdout "\"cloud_points\":3,\"non_finite_dropped\":2")
  sc_exit_code_test(region_non_finite_count 0 "dropped 2 of 5 points with a non-finite" region
                    --cloud ${_d}/cloud_with_nan.pcd --segment ${_seg} --json)
  unset(_ec_stdout)
endif()
