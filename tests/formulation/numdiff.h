// Central finite differences on manifolds, for the numdiff-twin tests of formulation/.
#pragma once

#include <functional>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/ocp/state_space.h"

namespace spatialchain::testing {

// d f(x ⊕ δ) / dδ at δ = 0 for a vector-valued f.
inline Eigen::MatrixXd NumDiffState(const StateSpace& space, const Eigen::VectorXd& x,
                                    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                    double h = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), space.ndx());
  Eigen::VectorXd xp(space.nx()), xm(space.nx()), d = Eigen::VectorXd::Zero(space.ndx());
  for (int i = 0; i < space.ndx(); ++i) {
    d.setZero();
    d[i] = h;
    space.Integrate(x, d, xp);
    d[i] = -h;
    space.Integrate(x, d, xm);
    J.col(i) = (f(xp) - f(xm)) / (2 * h);
  }
  return J;
}

// Same for a manifold-valued g: columns are (g(x ⊕ hδ) ⊖ g(x ⊕ −hδ)) / 2h measured at g(x).
inline Eigen::MatrixXd NumDiffStateToState(
    const StateSpace& in, const StateSpace& out, const Eigen::VectorXd& x,
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& g, double h = 1e-6) {
  const Eigen::VectorXd g0 = g(x);
  Eigen::MatrixXd J(out.ndx(), in.ndx());
  Eigen::VectorXd xp(in.nx()), xm(in.nx()), d = Eigen::VectorXd::Zero(in.ndx());
  Eigen::VectorXd dp(out.ndx()), dm(out.ndx());
  for (int i = 0; i < in.ndx(); ++i) {
    d.setZero();
    d[i] = h;
    in.Integrate(x, d, xp);
    d[i] = -h;
    in.Integrate(x, d, xm);
    out.Difference(g0, g(xp), dp);
    out.Difference(g0, g(xm), dm);
    J.col(i) = (dp - dm) / (2 * h);
  }
  return J;
}

// Relative error ‖A − B‖∞ / max(1, ‖B‖∞).
inline double RelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

// Random unit quaternion; every fourth one has w ≈ 0 (rotations near π), the hard case.
inline Eigen::Quaterniond RandomQuaternion(std::mt19937& rng, int index) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector4d v(n(rng), n(rng), n(rng), n(rng));
  if (index % 4 == 3) v[3] = 1e-4 * n(rng);
  v.normalize();
  return Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
}

inline Eigen::VectorXd RandomPose(std::mt19937& rng, int index) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd x(7);
  x.head<3>() << u(rng), u(rng), u(rng);
  x.tail<4>() = RandomQuaternion(rng, index).coeffs();
  return x;
}

}  // namespace spatialchain::testing
