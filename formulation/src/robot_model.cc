#include "spatialchain/formulation/robot_model.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace spatialchain {

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
  }
  return "?";
}

std::vector<std::string> RobotModel::StageNames() const {
  std::vector<std::string> names = {"base_x", "base_y", "base_yaw"};
  for (const auto& j : joints) names.push_back(j.name);
  return names;
}

ChainConfiguration ChainConfiguration::Parse(const std::string& text, int num_joints) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  int index = 0;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw std::invalid_argument("configuration entry " + std::to_string(index) + " ('" + item +
                                  "') is not a number");
    }
    ++index;
  }
  if (static_cast<int>(v.size()) != 3 + num_joints) {
    throw std::invalid_argument("configuration: expected " + std::to_string(3 + num_joints) +
                                " numbers (x,y,yaw and " + std::to_string(num_joints) +
                                " joints), got " + std::to_string(v.size()));
  }
  ChainConfiguration c;
  c.x = v[0];
  c.y = v[1];
  c.yaw = v[2];
  c.q = Eigen::Map<Eigen::VectorXd>(v.data() + 3, num_joints);
  return c;
}

ChainConfiguration ChainConfiguration::Neutral(const RobotModel& robot) {
  ChainConfiguration c;
  c.q = Eigen::VectorXd::Zero(robot.num_joints());
  if (robot.home.size() == robot.num_joints() && robot.num_joints() > 0) {
    c.q = robot.home;
    return c;
  }
  for (int i = 0; i < robot.num_joints(); ++i) {
    const auto& j = robot.joints[i];
    if (std::isfinite(j.lower) && std::isfinite(j.upper) && (0.0 < j.lower || 0.0 > j.upper)) {
      c.q[i] = 0.5 * (j.lower + j.upper);
    }
  }
  return c;
}

void ChainConfiguration::Validate(const RobotModel& robot) const {
  auto check = [](double v, const std::string& name) {
    if (!std::isfinite(v)) throw std::invalid_argument("configuration: " + name + " is not finite");
  };
  check(x, "base x");
  check(y, "base y");
  check(yaw, "base yaw");
  if (q.size() != robot.num_joints()) {
    throw std::invalid_argument("configuration: expected " + std::to_string(robot.num_joints()) +
                                " joint positions, got " + std::to_string(q.size()));
  }
  for (int i = 0; i < q.size(); ++i) {
    check(q[i], "q[" + std::to_string(i) + "] (" + robot.joints[i].name + ")");
  }
}

}  // namespace spatialchain
