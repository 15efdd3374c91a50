#include "spatialchain/formulation/sphere_plane_constraint.h"

#include <cmath>
#include <stdexcept>

#include "spatialchain/formulation/whole_body_kinematics.h"

namespace spatialchain {
namespace {

int CountRows(const std::vector<SpherePlanes>& planes) {
  int n = 0;
  for (const auto& p : planes) n += static_cast<int>(p.offsets.size());
  return n;
}

struct PlaneData final : ConstraintData {
  PlaneData(const RobotModel& robot, int nc, int nu)
      : ConstraintData(nc, 3 + robot.num_joints(), nu), kin(robot), jp(3, 3 + robot.num_joints()) {}
  WholeBodyKinematics kin;
  Eigen::MatrixXd jp;
};

struct PropagatedData final : ConstraintData {
  PropagatedData(const DynamicsModel& f, const ConstraintModel& c)
      : ConstraintData(c.nc(), f.state().ndx(), f.nu()),
        dynamics(f.CreateData()),
        inner(c.CreateData()) {}
  std::unique_ptr<DynamicsData> dynamics;
  std::unique_ptr<ConstraintData> inner;
};

}  // namespace

SpherePlaneConstraint::SpherePlaneConstraint(std::shared_ptr<const RobotModel> robot,
                                             const SphereSet& spheres,
                                             std::vector<SpherePlanes> planes, double margin,
                                             int nu, int slack_index)
    : ConstraintModel(std::make_shared<EuclideanSpace>(3 + (robot ? robot->num_joints() : 0)),
                      CountRows(planes), nu),
      robot_(std::move(robot)),
      planes_(std::move(planes)),
      margin_(margin),
      slack_(slack_index) {
  if (!robot_) throw std::invalid_argument("SpherePlaneConstraint: robot must be set");
  if (!std::isfinite(margin))
    throw std::invalid_argument("SpherePlaneConstraint: margin not finite");
  if (slack_ >= nu || slack_ < -1) {
    throw std::invalid_argument("SpherePlaneConstraint: slack index " + std::to_string(slack_) +
                                " outside [-1, " + std::to_string(nu) + ")");
  }
  for (const auto& p : planes_) {
    if (p.sphere < 0 || p.sphere >= static_cast<int>(spheres.spheres.size())) {
      throw std::invalid_argument("SpherePlaneConstraint: sphere index " +
                                  std::to_string(p.sphere) + " outside the sphere set of " +
                                  std::to_string(spheres.spheres.size()));
    }
    if (p.normals.cols() != p.offsets.size() || !p.normals.allFinite() || !p.offsets.allFinite()) {
      throw std::invalid_argument("SpherePlaneConstraint: sphere " + std::to_string(p.sphere) +
                                  " has " + std::to_string(p.normals.cols()) + " normals and " +
                                  std::to_string(p.offsets.size()) +
                                  " offsets (expected equal counts, all finite)");
    }
    spheres_.push_back(spheres.spheres[p.sphere]);
  }
}

std::unique_ptr<ConstraintData> SpherePlaneConstraint::CreateData() const {
  return std::make_unique<PlaneData>(*robot_, nc(), nu());
}

void SpherePlaneConstraint::Calc(ConstraintData* data, const ConstVectorRef& x,
                                 const ConstVectorRef& u) const {
  auto* d = static_cast<PlaneData*>(data);
  d->kin.Update(x);
  const double slack = slack_ >= 0 ? u[slack_] : 0.0;
  int row = 0;
  for (std::size_t i = 0; i < planes_.size(); ++i) {
    const BodySphere& s = spheres_[i];
    const Eigen::Vector3d c = d->kin.body(s.body) * s.centre;
    const int m = static_cast<int>(planes_[i].offsets.size());
    auto rows = d->c.segment(row, m);
    rows.noalias() = planes_[i].normals.transpose() * c;  // no temporary
    rows -= planes_[i].offsets;
    rows.array() += s.radius + margin_ - slack;
    row += m;
  }
}

void SpherePlaneConstraint::CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                                     const ConstVectorRef& u) const {
  auto* d = static_cast<PlaneData*>(data);
  Calc(data, x, u);
  d->Cu.setZero();
  if (slack_ >= 0) d->Cu.col(slack_).setConstant(-1.0);
  int row = 0;
  for (std::size_t i = 0; i < planes_.size(); ++i) {
    const BodySphere& s = spheres_[i];
    d->kin.PointJacobian(s.body, d->kin.body(s.body) * s.centre, d->jp);
    const int m = static_cast<int>(planes_[i].offsets.size());
    d->Cx.middleRows(row, m).noalias() = planes_[i].normals.transpose() * d->jp;
    row += m;
  }
}

PropagatedConstraint::PropagatedConstraint(std::shared_ptr<const DynamicsModel> dynamics,
                                           std::shared_ptr<const ConstraintModel> inner)
    : ConstraintModel(dynamics ? dynamics->state_ptr() : nullptr, inner ? inner->nc() : 0,
                      dynamics ? dynamics->nu() : 0),
      dynamics_(std::move(dynamics)),
      inner_(std::move(inner)) {
  if (!inner_) throw std::invalid_argument("PropagatedConstraint: inner constraint must be set");
  if (inner_->nu() != dynamics_->nu() || inner_->state().nx() != dynamics_->next_state().nx()) {
    throw std::invalid_argument("PropagatedConstraint: inner constraint expects (nx " +
                                std::to_string(inner_->state().nx()) + ", nu " +
                                std::to_string(inner_->nu()) + "), the propagation gives (nx " +
                                std::to_string(dynamics_->next_state().nx()) + ", nu " +
                                std::to_string(dynamics_->nu()) + ")");
  }
}

std::unique_ptr<ConstraintData> PropagatedConstraint::CreateData() const {
  return std::make_unique<PropagatedData>(*dynamics_, *inner_);
}

void PropagatedConstraint::Calc(ConstraintData* data, const ConstVectorRef& x,
                                const ConstVectorRef& u) const {
  auto* d = static_cast<PropagatedData*>(data);
  dynamics_->Calc(d->dynamics.get(), x, u);
  inner_->Calc(d->inner.get(), d->dynamics->xnext, u);
  d->c = d->inner->c;
}

void PropagatedConstraint::CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                                    const ConstVectorRef& u) const {
  auto* d = static_cast<PropagatedData*>(data);
  dynamics_->Calc(d->dynamics.get(), x, u);
  dynamics_->CalcDiff(d->dynamics.get(), x, u);
  inner_->Calc(d->inner.get(), d->dynamics->xnext, u);
  inner_->CalcDiff(d->inner.get(), d->dynamics->xnext, u);
  d->c = d->inner->c;
  d->Cx.noalias() = d->inner->Cx * d->dynamics->Fx;
  d->Cu = d->inner->Cu;
  d->Cu.noalias() += d->inner->Cx * d->dynamics->Fu;
}

}  // namespace spatialchain
