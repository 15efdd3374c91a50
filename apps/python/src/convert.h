// Python values → the toolkit's types, with errors that name the field (std::invalid_argument,
// raised in Python as ValueError), and the toolkit's types → numpy arrays.
#pragma once

#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/pose.h"
#include "spatialchain/formulation/robot_model.h"

namespace spatialchain::python {

namespace py = pybind11;

// Any array-like of numbers (list, tuple, numpy array) with `size` entries (−1: any), all
// finite unless allow_nonfinite. Throws std::invalid_argument "field: expected …, got …".
Eigen::VectorXd VectorArg(const py::handle& value, const std::string& field, int size = -1,
                          bool allow_nonfinite = false);
// A 2-D array-like with `rows` × `cols` entries (−1: any), finite.
Eigen::MatrixXd MatrixArg(const py::handle& value, const std::string& field, int rows = -1,
                          int cols = -1);
// A pose: 7 coordinates [px py pz qx qy qz qw] (quaternion normalised; its norm must be within
// 1e-3 of 1) or a 4×4 homogeneous matrix.
Eigen::Isometry3d PoseArg(const py::handle& value, const std::string& field);
Eigen::Vector3d Vector3Arg(const py::handle& value, const std::string& field);
double NumberArg(const py::handle& value, const std::string& field);
std::string StringArg(const py::handle& value, const std::string& field);

// Configuration [x, y, yaw, q1, …, qn] of `robot`, validated (size, NaN).
ChainConfiguration ConfigArg(const RobotModel& robot, const py::handle& value,
                             const std::string& field = "config");
Eigen::VectorXd ConfigArray(const ChainConfiguration& config);

// Rows of poses [px py pz qx qy qz qw] as an (n, 7) array.
Eigen::MatrixXd PoseRows(const std::vector<Eigen::Isometry3d>& poses);

// Value of key `key` of a Python dict, or None.
py::object DictGet(const py::dict& d, const char* key);
// Throws std::invalid_argument naming the first key of `d` not in `known` (listing them).
void RejectUnknownKeys(const py::dict& d, const std::vector<std::string>& known,
                       const std::string& field);

}  // namespace spatialchain::python
