#include "spatialchain/formulation/manipulability.h"

#include <Eigen/SVD>

#include "spatialchain/formulation/kinematics.h"

namespace spatialchain {

void ArmJacobian(const RobotModel& robot, const ChainConfiguration& config, Eigen::MatrixXd* J,
                 std::vector<Eigen::MatrixXd>* hessian) {
  const int n = robot.num_joints();
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, config, &poses, &tool);
  const Eigen::Vector3d p = tool.translation();
  std::vector<Eigen::Vector3d> a(n), o(n);
  std::vector<bool> prismatic(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d frame = poses[i] * robot.joints[i].origin;
    a[i] = frame.linear() * robot.joints[i].axis;
    o[i] = frame.translation();
    prismatic[i] = robot.joints[i].type == JointType::kPrismatic;
  }
  J->setZero(6, n);
  for (int j = 0; j < n; ++j) {
    if (prismatic[j]) {
      J->col(j).head<3>() = a[j];
    } else {
      J->col(j) << a[j].cross(p - o[j]), a[j];
    }
  }
  if (!hessian) return;
  hessian->assign(n, Eigen::MatrixXd::Zero(6, n));
  // Joint i moves what lies beyond it: a revolute one turns free vectors v by a_i × v and
  // points x by a_i × (x − o_i); a prismatic one shifts points by a_i.
  for (int i = 0; i < n; ++i) {
    Eigen::MatrixXd& H = (*hessian)[i];
    const Eigen::Vector3d dp = prismatic[i] ? a[i] : Eigen::Vector3d(a[i].cross(p - o[i]));
    for (int j = 0; j < n; ++j) {
      const bool distal = i < j;  // joint j (axis and origin) moves with joint i
      const Eigen::Vector3d da =
          distal && !prismatic[i] ? Eigen::Vector3d(a[i].cross(a[j])) : Eigen::Vector3d::Zero();
      if (prismatic[j]) {
        H.col(j).head<3>() = da;
        continue;
      }
      // d(p − o_j): both ends move with joint i when distal (a prismatic i shifts both).
      Eigen::Vector3d dr = Eigen::Vector3d::Zero();
      if (!distal) {
        dr = dp;
      } else if (!prismatic[i]) {
        dr = a[i].cross(p - o[j]);
      }
      H.col(j) << da.cross(p - o[j]) + a[j].cross(dr), da;
    }
  }
}

double Manipulability(const RobotModel& robot, const ChainConfiguration& config,
                      Eigen::VectorXd* gradient) {
  Eigen::MatrixXd J;
  std::vector<Eigen::MatrixXd> H;
  ArmJacobian(robot, config, &J, gradient ? &H : nullptr);
  const int n = robot.num_joints();
  if (n == 0) {
    if (gradient) gradient->resize(0);
    return 0.0;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  const int r = static_cast<int>(s.size());
  double m = 1.0;
  for (int k = 0; k < r; ++k) m *= s[k];
  if (!gradient) return m;
  // Products of all singular values but the k-th (no division: finite at singularities).
  Eigen::VectorXd others = Eigen::VectorXd::Ones(r);
  for (int k = 0; k < r; ++k) {
    for (int l = 0; l < r; ++l) {
      if (l != k) others[k] *= s[l];
    }
  }
  gradient->setZero(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < r; ++k) {
      (*gradient)[i] += others[k] * svd.matrixU().col(k).dot(H[i] * svd.matrixV().col(k));
    }
  }
  return m;
}

}  // namespace spatialchain
