# libFuzzer targets of the input loaders (option SPATIALCHAIN_FUZZ, preset `fuzz`, scripts/fuzz.sh).
# Only what the loaders need is built: sc_formulation and sc_sos (the scenario parser's alpha /
# collision-form names) as libraries, and the loaders' own files of regions/ and apps/ in one
# static library here - not the solvers, the CGAL regions or the controllers - so that the
# fuzz build stays short. All of it: ASan + UBSan + -fsanitize=fuzzer-no-link (top CMakeLists);
# the targets add -fsanitize=fuzzer (libFuzzer's main).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SPATIALCHAIN_FUZZ needs clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}")
endif()
pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)
find_package(embree 3 REQUIRED)

set(_root ${PROJECT_SOURCE_DIR})
add_library(sc_fuzz_loaders STATIC
  # clouds (fuzz_pcd, fuzz_xyz)
  ${_root}/regions/src/point_cloud.cc
  ${_root}/regions/src/point_cloud_io.cc
  # scenarios (fuzz_scenario) and steps.csv (fuzz_steps_csv)
  ${_root}/regions/src/obstacle_box.cc
  ${_root}/regions/src/region.cc
  ${_root}/apps/control/src/settings.cc
  controller_ids.cc
  ${_root}/apps/sim/src/scenario.cc
  ${_root}/apps/sim/src/generators.cc
  ${_root}/apps/sim/src/sensor.cc
  ${_root}/apps/sim/src/ray_sensor.cc
  ${_root}/apps/sim/src/box_ray_caster.cc
  ${_root}/apps/sim/src/paths.cc
  ${_root}/apps/sim/src/audit.cc
  ${_root}/apps/sim/src/ground_truth.cc
  ${_root}/apps/sim/src/ground_truth_model.cc
  # region JSON (fuzz_region_json)
  ${_root}/apps/cli/json_io.cc
  ${_root}/apps/cli/region_json.cc
  # ablation grid files (fuzz_grid)
  ${_root}/apps/sim/src/ablation_grid.cc)
target_include_directories(sc_fuzz_loaders PUBLIC
  ${_root}/regions/include ${_root}/sos/include ${_root}/apps/control/include
  ${_root}/apps/sim/include ${_root}/apps/report/include ${_root}/solvers/include
  ${_root}/apps/cli)
target_compile_definitions(sc_fuzz_loaders PRIVATE SC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sc_fuzz_loaders PUBLIC sc_sos nlohmann_json::nlohmann_json fmt::fmt
                      yaml-cpp PkgConfig::FCL embree)

# sc_fuzz_target(NAME): fuzz/NAME.cc, one LLVMFuzzerTestOneInput.
function(sc_fuzz_target name)
  add_executable(${name} ${name}.cc fuzz_util.h)
  target_link_libraries(${name} PRIVATE sc_fuzz_loaders spatialchain_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE SC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

foreach(t fuzz_urdf fuzz_scenario fuzz_pcd fuzz_xyz fuzz_region_json fuzz_shape_spec
          fuzz_steps_csv fuzz_grid)
  sc_fuzz_target(${t})
endforeach()
add_custom_target(sc_fuzz_all DEPENDS fuzz_urdf fuzz_scenario fuzz_pcd fuzz_xyz fuzz_region_json
                                      fuzz_shape_spec fuzz_steps_csv fuzz_grid)
