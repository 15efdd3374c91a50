# `import spatialchain`: pybind11 bindings over the toolkit's libraries. The module is built into
# this folder of the build tree (build/<preset>/apps/python), so PYTHONPATH=<that folder> imports
# it without installing anything.

# Debian's python3-numpy and python3-pybind11 belong to the system interpreter; a python3 found
# first on PATH (pyenv, a virtualenv) may lack them. -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.6 CONFIG REQUIRED)

# Target sc_python (the CLI owns the target name "spatialchain"); the file is spatialchain.*.so.
pybind11_add_module(sc_python MODULE NO_EXTRAS  # no LTO: link time on 2 shared cores
  src/module.cc
  src/convert.cc
  src/robot.cc
  src/problem.cc
  src/solvers.cc
  src/regions.cc
  src/yaml_text.cc
  src/sim.cc)
target_link_libraries(sc_python PRIVATE sc_sim sc_compare sc_solvers sc_sos sc_regions
                      sc_formulation spatialchain_warnings)
set_target_properties(sc_python PROPERTIES OUTPUT_NAME spatialchain
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# For tests/python (the CTest entries live under tests/, where testing is enabled).
set(SC_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "interpreter of the Python module")
