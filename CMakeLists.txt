cmake_minimum_required(VERSION 3.25)
project(spatialchain VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SPATIALCHAIN_BUILD_TESTS "Build the unit tests" ON)
option(SPATIALCHAIN_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(SPATIALCHAIN_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
# libFuzzer targets of the input loaders (fuzz/; clang only; preset fuzz, scripts/fuzz.sh). Builds
# the loaders and fuzz targets only: no tests, benchmarks, solvers or apps.
option(SPATIALCHAIN_FUZZ "Build the libFuzzer targets (ASan + UBSan)" OFF)

if(SPATIALCHAIN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SPATIALCHAIN_FUZZ)
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for our own code only (targets opt in through spatialchain_warnings).
add_library(spatialchain_warnings INTERFACE)
target_compile_options(spatialchain_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# SC_SKIP_DIRS (developer aid): folders to leave out of this build tree, e.g. "sos;regions".
set(SC_SKIP_DIRS "" CACHE STRING "Top-level folders to leave out (developer aid)")

add_subdirectory(formulation)
if(SPATIALCHAIN_FUZZ)
  add_subdirectory(sos)
  add_subdirectory(fuzz)
  return()
endif()
foreach(dir solvers sos regions apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST SC_SKIP_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()

if(SPATIALCHAIN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(SPATIALCHAIN_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
