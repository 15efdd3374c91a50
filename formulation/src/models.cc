#include "spatialchain/ocp/models.h"

#include <limits>
#include <stdexcept>
#include <string>

namespace spatialchain {
namespace {
void RequirePositive(int n, const char* what) {
  if (n < 0)
    throw std::invalid_argument(std::string(what) + " must be >= 0, got " + std::to_string(n));
}
}  // namespace

DynamicsData::DynamicsData(int nx_next, int ndx, int ndx_next, int nu)
    : xnext(Eigen::VectorXd::Zero(nx_next)),
      Fx(Eigen::MatrixXd::Zero(ndx_next, ndx)),
      Fu(Eigen::MatrixXd::Zero(ndx_next, nu)) {}

DynamicsModel::DynamicsModel(std::shared_ptr<const StateSpace> state,
                             std::shared_ptr<const StateSpace> next, int nu)
    : state_(std::move(state)), next_(std::move(next)), nu_(nu) {
  if (!state_ || !next_) throw std::invalid_argument("DynamicsModel: state spaces must be set");
  RequirePositive(nu, "DynamicsModel: nu");
}

std::unique_ptr<DynamicsData> DynamicsModel::CreateData() const {
  return std::make_unique<DynamicsData>(next_->nx(), state_->ndx(), next_->ndx(), nu_);
}

ResidualData::ResidualData(int nr, int ndx, int nu)
    : r(Eigen::VectorXd::Zero(nr)),
      Rx(Eigen::MatrixXd::Zero(nr, ndx)),
      Ru(Eigen::MatrixXd::Zero(nr, nu)) {}

ResidualModel::ResidualModel(std::shared_ptr<const StateSpace> state, int nr, int nu)
    : state_(std::move(state)), nr_(nr), nu_(nu) {
  if (!state_) throw std::invalid_argument("ResidualModel: state space must be set");
  RequirePositive(nr, "ResidualModel: nr");
  RequirePositive(nu, "ResidualModel: nu");
}

std::unique_ptr<ResidualData> ResidualModel::CreateData() const {
  return std::make_unique<ResidualData>(nr_, state_->ndx(), nu_);
}

ConstraintData::ConstraintData(int nc, int ndx, int nu)
    : c(Eigen::VectorXd::Zero(nc)),
      Cx(Eigen::MatrixXd::Zero(nc, ndx)),
      Cu(Eigen::MatrixXd::Zero(nc, nu)) {}

ConstraintModel::ConstraintModel(std::shared_ptr<const StateSpace> state, int nc, int nu)
    : state_(std::move(state)), nc_(nc), nu_(nu) {
  if (!state_) throw std::invalid_argument("ConstraintModel: state space must be set");
  RequirePositive(nc, "ConstraintModel: nc");
  RequirePositive(nu, "ConstraintModel: nu");
}

std::unique_ptr<ConstraintData> ConstraintModel::CreateData() const {
  return std::make_unique<ConstraintData>(nc_, state_->ndx(), nu_);
}

ScalarCostData::ScalarCostData(int ndx, int nu)
    : Lx(Eigen::VectorXd::Zero(ndx)),
      Lu(Eigen::VectorXd::Zero(nu)),
      Lxx(Eigen::MatrixXd::Zero(ndx, ndx)),
      Luu(Eigen::MatrixXd::Zero(nu, nu)),
      Lux(Eigen::MatrixXd::Zero(nu, ndx)) {}

ScalarCostModel::ScalarCostModel(std::shared_ptr<const StateSpace> state, int nu)
    : state_(std::move(state)), nu_(nu) {
  if (!state_) throw std::invalid_argument("ScalarCostModel: state space must be set");
  RequirePositive(nu, "ScalarCostModel: nu");
}

double ScalarCostModel::LowerBound() const { return -std::numeric_limits<double>::infinity(); }

std::unique_ptr<ScalarCostData> ScalarCostModel::CreateData() const {
  return std::make_unique<ScalarCostData>(state_->ndx(), nu_);
}

// ------------------------------------------------------------------------------ residuals
ControlResidual::ControlResidual(std::shared_ptr<const StateSpace> state, Eigen::VectorXd u_ref)
    : ResidualModel(std::move(state), static_cast<int>(u_ref.size()),
                    static_cast<int>(u_ref.size())),
      u_ref_(std::move(u_ref)) {}

void ControlResidual::Calc(ResidualData* data, const ConstVectorRef&,
                           const ConstVectorRef& u) const {
  data->r = u - u_ref_;
}

void ControlResidual::set_reference(const ConstVectorRef& u_ref) {
  if (u_ref.size() != u_ref_.size()) {
    throw std::invalid_argument("ControlResidual::set_reference: expected " +
                                std::to_string(u_ref_.size()) + " values");
  }
  u_ref_ = u_ref;
}

void ControlResidual::CalcDiff(ResidualData* data, const ConstVectorRef&,
                               const ConstVectorRef&) const {
  data->Rx.setZero();
  data->Ru.setIdentity();
}

namespace {
struct StateResidualData final : ResidualData {
  StateResidualData(int nr, int ndx, int nu) : ResidualData(nr, ndx, nu), J0(nr, ndx) {}
  Eigen::MatrixXd J0;
};
}  // namespace

StateResidual::StateResidual(std::shared_ptr<const StateSpace> state, Eigen::VectorXd x_ref, int nu)
    : ResidualModel(state, state->ndx(), nu), x_ref_(std::move(x_ref)) {
  std::string why;
  if (!state->IsValidPoint(x_ref_, &why))
    throw std::invalid_argument("StateResidual: reference " + why);
}

std::unique_ptr<ResidualData> StateResidual::CreateData() const {
  return std::make_unique<StateResidualData>(nr(), state().ndx(), nu());
}

void StateResidual::Calc(ResidualData* data, const ConstVectorRef& x, const ConstVectorRef&) const {
  state().Difference(x_ref_, x, data->r);
}

void StateResidual::CalcDiff(ResidualData* data, const ConstVectorRef& x,
                             const ConstVectorRef&) const {
  auto* d = static_cast<StateResidualData*>(data);
  state().JacobiansDifference(x_ref_, x, d->J0, d->Rx);
  d->Ru.setZero();
}

}  // namespace spatialchain
