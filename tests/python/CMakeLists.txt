# pytest on the Python module (apps/python) in the build tree: the tests in apps/python/tests
# and the example in its short mode. Label "python", not "unit": an extension module built with
# the sanitizers cannot be loaded into the uninstrumented interpreter. One CTest entry per test
# file, so that they run in parallel and a failure names its file.
if(NOT TARGET sc_python)
  return()
endif()
set(SC_PYTHON_DIR ${PROJECT_SOURCE_DIR}/apps/python)
set(SC_PYTHON_ENV
    "PYTHONPATH=$<TARGET_FILE_DIR:sc_python>"
    "SC_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "PYTHONDONTWRITEBYTECODE=1"
    "MPLBACKEND=Agg")
file(GLOB SC_PYTHON_TESTS CONFIGURE_DEPENDS ${SC_PYTHON_DIR}/tests/test_*.py)
foreach(test_file ${SC_PYTHON_TESTS})
  get_filename_component(test_name ${test_file} NAME_WE)
  add_test(NAME python_${test_name}
           COMMAND ${SC_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python_${test_name} PROPERTIES LABELS python
                       ENVIRONMENT "${SC_PYTHON_ENV}" TIMEOUT 120)
endforeach()
add_test(NAME python_example_ablation
         COMMAND ${SC_PYTHON_EXECUTABLE} ${SC_PYTHON_DIR}/examples/ablation.py --quick
                 --out ${CMAKE_CURRENT_BINARY_DIR}/ablation_quick.png
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python_example_ablation PROPERTIES LABELS python
                     ENVIRONMENT "${SC_PYTHON_ENV}" TIMEOUT 120)
