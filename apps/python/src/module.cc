// `import spatialchain`: the toolkit's robots, problems, backends, α, free regions and closed
// loop for Python (pybind11). Errors: std::invalid_argument (bad input) → ValueError with the
// C++ message; any other C++ exception → RuntimeError.
#include <exception>
#include <stdexcept>

#include <pybind11/pybind11.h>

#include "bindings.h"

namespace spatialchain::python {
namespace {

void TranslateExceptions(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const py::builtin_exception&) {
    throw;  // pybind11's own (cast errors, py::value_error …): its translator sets them
  } catch (const py::error_already_set&) {
    throw;
  } catch (const std::invalid_argument& e) {
    PyErr_SetString(PyExc_ValueError, e.what());
  } catch (const std::exception& e) {
    PyErr_SetString(PyExc_RuntimeError, e.what());
  }
}

}  // namespace
}  // namespace spatialchain::python

PYBIND11_MODULE(spatialchain, m) {
  using namespace spatialchain::python;
  m.doc() =
      "spatialchain: whole-body-safe reactive control of mobile manipulators (C++17 toolkit). "
      "Robots from URDF, the spatial-chain problem and its derivatives, every solver backend, "
      "the scaling factor alpha, free regions, closed-loop episodes and experiments.";
  py::register_exception_translator(&TranslateExceptions);
  BindRobot(m);
  BindProblem(m);
  BindSolvers(m);
  BindRegions(m);
  BindSim(m);
}
