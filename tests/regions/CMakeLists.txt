# Perception and free-region tests. FCL (ground truth for "no obstacle intersects the region").
pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)
sc_add_test(sc_regions_test
  SOURCES test_perception.cc test_polytope.cc test_regions.cc test_keep_hull.cc test_liu_region.cc test_dense_regions.cc region_test_util.cc
  LIBS sc_regions PkgConfig::FCL)
sc_add_test(test_esdf SOURCES test_esdf.cc LIBS sc_regions sc_ocp)
# Cloud-file size caps and the non-finite count (issue 18).
sc_add_test(test_cloud_limits SOURCES test_cloud_limits.cc LIBS sc_regions)
