sc_add_test(sc_sos_test
  SOURCES polynomial_test.cc sdp_test.cc region_test.cc support_test.cc putinar_test.cc
          alpha_test.cc collision_constraint_test.cc
  LIBS sc_sos)

# Allocation counting replaces the global operator new: a binary of its own.
sc_add_test(sc_sos_alloc_test SOURCES alloc_test.cc LIBS sc_sos)

# Independent containment check against FCL (FCL stays in this test).
pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)
sc_add_test(sc_sos_fcl_test SOURCES fcl_containment_test.cc LIBS sc_sos PkgConfig::FCL)

# The gradcheck library on the problem sets of apps/ (skipped when apps/ is left out).
if(TARGET sc_gradcheck AND TARGET sc_apps)
  sc_add_test(sc_gradcheck_test SOURCES gradcheck_test.cc LIBS sc_gradcheck sc_apps)
endif()
