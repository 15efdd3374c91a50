# sc_regions: perception (clouds, sampled obstacles, k-d tree) and per-link convex free regions.
# Knows only clouds, trees and polytopes: no dependency on formulation/, solvers/ or sos/.
# CGAL (GPL-3.0-or-later) is used privately, in src/polytope.cc only.
find_package(CGAL REQUIRED)
# dynamicEDT3D (BSD, Debian libdynamicedt3d-dev): the ESDF of the SLQ-MPC baseline, used in
# src/esdf.cc only. Through pkg-config: its CMake config adds octomap link flags it does not need.
pkg_check_modules(DYNAMICEDT3D REQUIRED IMPORTED_TARGET dynamicEDT3D)

add_library(sc_regions
  src/point_cloud.cc
  src/point_cloud_io.cc
  src/obstacle_box.cc
  src/kdtree_cloud.cc
  src/link_seed.cc
  src/region.cc
  src/region_builder.cc
  src/polytope.cc
  src/esdf.cc)
target_include_directories(sc_regions PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# nanoflann is header-only (/usr/include/nanoflann.hpp), used in src/kdtree_cloud.cc only.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
find_package(Threads REQUIRED)
target_include_directories(sc_regions SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(sc_regions PUBLIC Eigen3::Eigen
                      PRIVATE CGAL::CGAL Threads::Threads PkgConfig::DYNAMICEDT3D spatialchain_warnings)
