// The pieces of the `spatialchain` Python module: one Bind* function per area, each in its own
// file, called by module.cc.
#pragma once

#include <pybind11/pybind11.h>

namespace spatialchain::python {

namespace py = pybind11;

void BindRobot(py::module_& m);    // robot.cc: URDF + sidecar, stages, forward kinematics
void BindProblem(py::module_& m);  // problem.cc: the spatial-chain problem and its derivatives
void BindSolvers(py::module_& m);  // solvers.cc: every backend, results, warm starts
void BindRegions(py::module_& m);  // regions.cc: α with its gradient, free regions
void BindSim(py::module_& m);      // sim.cc: closed-loop episodes and experiments

}  // namespace spatialchain::python
