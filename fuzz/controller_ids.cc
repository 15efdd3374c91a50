// The fuzz build's ControllerIds(): the scenario parser checks controller.id against the
// registry, whose source (apps/control/src/controller.cc) constructs every controller and so
// would pull the solvers, regions and OMPL into the fuzz build. Same ids, from the headers.
#include "spatialchain/control/controller.h"
#include "spatialchain/control/coupled_mpc_controller.h"
#include "spatialchain/control/neo_controller.h"
#include "spatialchain/control/rrt_controller.h"
#include "spatialchain/control/slq_mpc_controller.h"
#include "spatialchain/control/spatial_chain_controller.h"

namespace spatialchain {

std::vector<std::string> ControllerIds() {
  return {CoupledMpcController::kId, NeoController::kId, RrtController::kId, SlqMpcController::kId,
          SpatialChainController::kId};
}

}  // namespace spatialchain
