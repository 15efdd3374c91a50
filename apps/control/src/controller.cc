#include "spatialchain/control/controller.h"

#include <map>
#include <mutex>
#include <stdexcept>

#include "spatialchain/control/coupled_mpc_controller.h"
#include "spatialchain/control/neo_controller.h"
#include "spatialchain/control/rrt_controller.h"
#include "spatialchain/control/slq_mpc_controller.h"
#include "spatialchain/control/spatial_chain_controller.h"

namespace spatialchain {

Controller::Controller(const RobotModel& robot, double dt) : robot_(robot), dt_(dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("controller: dt must be > 0, got " + std::to_string(dt));
}
Controller::~Controller() = default;

bool Controller::wants_prior_map() const { return false; }
void Controller::SetPriorMap(const PriorMap&) {}
PlanningReport Controller::planning() const { return {}; }

void Controller::Reset(const Task& task, const ChainConfiguration& start) {
  start.Validate(robot_);
  task_ = task;
  DoReset(task, start);
  reset_ = true;
}

void MakeStop(ControlCommand* cmd, const std::string& reason) {
  cmd->u.setZero();
  cmd->stopped = true;
  cmd->scale = 0.0;
  cmd->reason = reason;
}

ControlCommand Controller::Stop(const std::string& reason) const {
  ControlCommand cmd;
  cmd.u = Eigen::VectorXd::Zero(robot_.num_stages());
  MakeStop(&cmd, reason);
  return cmd;
}

ControlCommand Controller::Step(const Observation& obs) {
  ControlCommand cmd;
  Step(obs, &cmd);
  return cmd;
}

void Controller::DoStepInto(const Observation& obs, ControlCommand* cmd) { *cmd = DoStep(obs); }

void Controller::Step(const Observation& obs, ControlCommand* cmd) {
  if (!reset_) throw std::logic_error(id() + ": Step before Reset");
  obs.measured.Validate(robot_);
  if (obs.cloud.rows() != 3) {
    throw std::invalid_argument(id() + ": observation cloud: expected 3 rows, got " +
                                std::to_string(obs.cloud.rows()));
  }
  try {
    DoStepInto(obs, cmd);
  } catch (const std::exception& e) {
    *cmd = Stop(std::string("controller failed: ") + e.what());
  }
  if (cmd->u.size() != robot_.num_stages() || !cmd->u.allFinite()) {
    const std::string got = std::to_string(cmd->u.size());
    *cmd = Stop("controller returned a command of size " + got + " or with non-finite values");
  }
  cmd->overrun = cmd->timing.total_us > dt_ * 1e6;
}

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, ControllerFactory> factories;
  Registry() {
    factories[SpatialChainController::kId] = [](const RobotModel& r, const ControllerSettings& s,
                                                const PerceptionSettings& p) {
      return std::make_unique<SpatialChainController>(r, s, p);
    };
    factories[RrtController::kId] = [](const RobotModel& r, const ControllerSettings& s,
                                       const PerceptionSettings&) {
      return std::make_unique<RrtController>(r, s.dt, RrtOptions{});
    };
    factories[NeoController::kId] = [](const RobotModel& r, const ControllerSettings& s,
                                       const PerceptionSettings& p) {
      return std::make_unique<NeoController>(r, s, p);
    };
    factories[SlqMpcController::kId] = [](const RobotModel& r, const ControllerSettings& s,
                                          const PerceptionSettings& p) {
      return std::make_unique<SlqMpcController>(r, s, p);
    };
    factories[CoupledMpcController::kId] = [](const RobotModel& r, const ControllerSettings& s,
                                              const PerceptionSettings& p) {
      return std::make_unique<CoupledMpcController>(r, s, p);
    };
  }
};
Registry& TheRegistry() {
  static Registry registry;
  return registry;
}

}  // namespace

void RegisterController(const std::string& id, ControllerFactory factory) {
  if (id.empty() || !factory) throw std::invalid_argument("RegisterController: empty id or factory");
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.factories[id] = std::move(factory);
}

std::vector<std::string> ControllerIds() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> ids;
  for (const auto& [id, f] : r.factories) ids.push_back(id);
  return ids;
}

std::unique_ptr<Controller> MakeController(const std::string& id, const RobotModel& robot,
                                           const ControllerSettings& settings,
                                           const PerceptionSettings& perception) {
  ControllerFactory factory;
  {
    Registry& r = TheRegistry();
    std::lock_guard<std::mutex> lock(r.mutex);
    auto it = r.factories.find(id);
    if (it != r.factories.end()) factory = it->second;
  }
  if (!factory) {
    std::string known;
    for (const auto& k : ControllerIds()) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument("unknown controller '" + id + "' (known: " + known + ")");
  }
  return factory(robot, settings, perception);
}

}  // namespace spatialchain
