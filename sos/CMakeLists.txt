# sc_sos: polynomials, SOS programs on SDP backends (CSDP, DSDP), the scaling factor α and the
# collision constraints. Sees sc_formulation (shapes, the ocp API); not regions/ or solvers/.
find_library(CSDP_LIBRARY NAMES sdp REQUIRED)
find_path(CSDP_INCLUDE_DIR csdp/declarations.h REQUIRED)
# DSDP exports dAlloc, dFree and dDot, as does ODE (loaded with OMPL by sc_control): whichever
# comes first in the process would serve both (ODE's exit-time destructor crashed in DSDP's
# dFree). The static archive with its symbols hidden keeps DSDP's to itself.
find_library(DSDP_ARCHIVE NAMES libdsdp.a dsdp REQUIRED)
find_path(DSDP_INCLUDE_DIR dsdp5.h PATH_SUFFIXES dsdp REQUIRED)
find_package(LAPACK REQUIRED)
find_package(BLAS REQUIRED)

add_library(sc_sos
  src/polynomial.cc
  src/sdp.cc
  src/sdp_csdp.cc
  src/sdp_dsdp.cc
  src/putinar.cc
  src/region.cc
  src/support.cc
  src/alpha.cc
  src/collision_constraint.cc)
target_include_directories(sc_sos PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CSDP_INCLUDE_DIR}
                                          ${DSDP_INCLUDE_DIR})
target_link_libraries(sc_sos PUBLIC sc_formulation
                             PRIVATE ${CSDP_LIBRARY} ${DSDP_ARCHIVE} LAPACK::LAPACK BLAS::BLAS m
                                     spatialchain_warnings)
if(DSDP_ARCHIVE MATCHES "\\.a$")
  target_link_options(sc_sos INTERFACE "LINKER:--exclude-libs,libdsdp.a")
endif()

# sc_gradcheck: every model of a stage-wise problem (with the SOS variants of its collision
# constraints) checked against finite differences (`spatialchain gradcheck`, the tests).
add_library(sc_gradcheck src/gradcheck.cc)
target_link_libraries(sc_gradcheck PUBLIC sc_sos PRIVATE spatialchain_warnings)
