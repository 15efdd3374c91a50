// Reading robots: URDF (urdfdom) plus an optional sidecar YAML for what URDF cannot express.
#pragma once

#include <string>

#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

struct RobotLoadOptions {
  // Tip link of the chain. Empty: the sidecar's `tip`, else the single deepest chain.
  std::string tip;
  // Sidecar file. Empty: "<urdf without .urdf>.sidecar.yaml" beside the URDF when it exists.
  // "none": do not read one.
  std::string sidecar;
};

// Throws std::invalid_argument with the file name and what is wrong (missing file, malformed
// XML, unsupported joint on the chain, ambiguous or branching chain without a tip, bad sidecar
// key or value).
RobotModel LoadRobotModel(const std::string& urdf_path, const RobotLoadOptions& options = {});

// Same from strings; `source` names the input in messages. Empty sidecar_yaml = no sidecar.
RobotModel ParseRobotModel(const std::string& urdf_xml, const std::string& source,
                           const std::string& tip = "", const std::string& sidecar_yaml = "",
                           const std::string& sidecar_source = "");

}  // namespace spatialchain
