#include "convert.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace spatialchain::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string ShapeText(const Array& a) {
  std::ostringstream os;
  os << "shape (";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) os << (i ? ", " : "") << a.shape(i);
  os << (a.ndim() == 1 ? ",)" : ")");
  return os.str();
}

Array ToArray(const py::handle& value, const std::string& field) {
  if (value.is_none()) throw std::invalid_argument(field + ": expected numbers, got None");
  if (py::isinstance<py::str>(value)) {
    throw std::invalid_argument(field + ": expected numbers, got the string '" +
                                value.cast<std::string>() + "'");
  }
  Array a = Array::ensure(value);
  if (!a) {
    throw std::invalid_argument(field + ": expected numbers, got " +
                                std::string(py::str(py::type::of(value).attr("__name__"))));
  }
  return a;
}

void RequireFinite(const double* data, py::ssize_t n, const std::string& field) {
  for (py::ssize_t i = 0; i < n; ++i) {
    if (!std::isfinite(data[i])) {
      throw std::invalid_argument(field + ": entry " + std::to_string(i) +
                                  " is not a finite number");
    }
  }
}

}  // namespace

Eigen::VectorXd VectorArg(const py::handle& value, const std::string& field, int size,
                          bool allow_nonfinite) {
  const Array a = ToArray(value, field);
  if (a.ndim() > 1) {
    throw std::invalid_argument(field + ": expected a 1-D array, got " + ShapeText(a));
  }
  const py::ssize_t n = a.size();
  if (size >= 0 && n != size) {
    throw std::invalid_argument(field + ": expected " + std::to_string(size) + " numbers, got " +
                                std::to_string(n));
  }
  if (!allow_nonfinite) RequireFinite(a.data(), n, field);
  return Eigen::Map<const Eigen::VectorXd>(a.data(), n);
}

Eigen::MatrixXd MatrixArg(const py::handle& value, const std::string& field, int rows, int cols) {
  const Array a = ToArray(value, field);
  const std::string want = "(" + (rows < 0 ? std::string("n") : std::to_string(rows)) + ", " +
                           (cols < 0 ? std::string("m") : std::to_string(cols)) + ")";
  if (a.ndim() != 2 || (rows >= 0 && a.shape(0) != rows) || (cols >= 0 && a.shape(1) != cols)) {
    throw std::invalid_argument(field + ": expected an array of shape " + want + ", got " +
                                ShapeText(a));
  }
  RequireFinite(a.data(), a.size(), field);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(a.data(), a.shape(0), a.shape(1));
}

Eigen::Isometry3d PoseArg(const py::handle& value, const std::string& field) {
  const Array a = ToArray(value, field);
  if (a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) {
    const Eigen::Matrix4d T = MatrixArg(value, field, 4, 4);
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0) {
      throw std::invalid_argument(field + ": expected a rotation in the upper-left 3x3 block");
    }
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = R;
    out.translation() = T.topRightCorner<3, 1>();
    return out;
  }
  if (a.ndim() != 1 || a.size() != 7) {
    throw std::invalid_argument(field +
                                ": expected a pose [px, py, pz, qx, qy, qz, qw] or a 4x4 "
                                "matrix, got " +
                                ShapeText(a));
  }
  Eigen::VectorXd x = VectorArg(value, field, 7);
  const double n = x.tail<4>().norm();
  if (std::abs(n - 1.0) > 1e-3) {
    throw std::invalid_argument(field + ": expected a unit quaternion qx, qy, qz, qw, got norm " +
                                std::to_string(n));
  }
  x.tail<4>() /= n;
  return ToIsometry(x);
}

Eigen::Vector3d Vector3Arg(const py::handle& value, const std::string& field) {
  return VectorArg(value, field, 3);
}

double NumberArg(const py::handle& value, const std::string& field) {
  if (py::isinstance<py::bool_>(value) ||
      !(py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value) ||
        py::hasattr(value, "__float__"))) {
    throw std::invalid_argument(field + ": expected a number, got " +
                                std::string(py::str(py::repr(value))));
  }
  return value.cast<double>();
}

std::string StringArg(const py::handle& value, const std::string& field) {
  if (!py::isinstance<py::str>(value)) {
    throw std::invalid_argument(field + ": expected a string, got " +
                                std::string(py::str(py::repr(value))));
  }
  return value.cast<std::string>();
}

ChainConfiguration ConfigArg(const RobotModel& robot, const py::handle& value,
                             const std::string& field) {
  const int n = 3 + robot.num_joints();
  const Eigen::VectorXd v = [&] {
    try {
      return VectorArg(value, field, -1, true);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(e.what()) + " (x, y, yaw, then " +
                                  std::to_string(robot.num_joints()) + " joints)");
    }
  }();
  if (v.size() != n) {
    throw std::invalid_argument(field + ": expected " + std::to_string(n) +
                                " numbers (x, y, yaw, then " + std::to_string(robot.num_joints()) +
                                " joints), got " + std::to_string(v.size()));
  }
  ChainConfiguration c;
  c.x = v[0];
  c.y = v[1];
  c.yaw = v[2];
  c.q = v.tail(robot.num_joints());
  try {
    c.Validate(robot);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(field + ": " + e.what());
  }
  return c;
}

Eigen::VectorXd ConfigArray(const ChainConfiguration& config) {
  Eigen::VectorXd v(3 + config.q.size());
  v << config.x, config.y, config.yaw, config.q;
  return v;
}

Eigen::MatrixXd PoseRows(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::MatrixXd out(static_cast<int>(poses.size()), 7);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    out.row(static_cast<int>(i)) = ToPoseVector(poses[i]).transpose();
  }
  return out;
}

py::object DictGet(const py::dict& d, const char* key) {
  return d.contains(key) ? py::reinterpret_borrow<py::object>(d[key]) : py::none();
}

void RejectUnknownKeys(const py::dict& d, const std::vector<std::string>& known,
                       const std::string& field) {
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    bool found = false;
    for (const auto& k : known) found = found || k == key;
    if (!found) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw std::invalid_argument(field + ": unknown key '" + key + "' (known: " + list + ")");
    }
  }
}

}  // namespace spatialchain::python
