#include "spatialchain/sim/audit.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>

#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/limits.h"
#include "spatialchain/formulation/input_file.h"

namespace spatialchain {
namespace {

// The first `count` comma-separated fields of `line` and the column (1-based char) of each.
std::vector<std::pair<std::string, int>> Fields(const std::string& line, std::size_t count) {
  std::vector<std::pair<std::string, int>> out;
  std::size_t start = 0;
  while (out.size() < count && start <= line.size()) {
    std::size_t end = line.find(',', start);
    if (end == std::string::npos) end = line.size();
    std::string f = line.substr(start, end - start);
    while (!f.empty() && (f.back() == '\r' || f.back() == ' ')) f.pop_back();
    std::size_t lead = 0;
    while (lead < f.size() && f[lead] == ' ') ++lead;
    out.emplace_back(f.substr(lead), static_cast<int>(start + lead + 1));
    start = end + 1;
  }
  return out;
}

[[noreturn]] void Bad(const std::string& path, int line, int column, const std::string& what) {
  throw std::invalid_argument(path + ":" + std::to_string(line) +
                              (column > 0 ? ":" + std::to_string(column) : std::string()) + ": " +
                              what);
}

std::vector<std::string> ExpectedColumns(int num_joints) {
  std::vector<std::string> names = {"t", "x", "y", "yaw"};
  for (int i = 1; i <= num_joints; ++i) names.push_back("q" + std::to_string(i));
  return names;
}

void CheckHeader(const std::string& path, const std::string& header, int num_joints) {
  const std::vector<std::string> expected = ExpectedColumns(num_joints);
  const auto fields = Fields(header, expected.size() + 1);
  std::string list = "t, x, y, yaw, q1..q" + std::to_string(num_joints);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (i >= fields.size() || fields[i].first != expected[i]) {
      Bad(path, 1, i < fields.size() ? fields[i].second : 0,
          "missing column '" + expected[i] + "' (expected the first columns " + list + ", got '" +
              (i < fields.size() ? fields[i].first : std::string()) + "')");
    }
  }
  const std::string extra = "q" + std::to_string(num_joints + 1);
  if (fields.size() > expected.size() && fields.back().first == extra) {
    Bad(path, 1, fields.back().second,
        "column '" + extra + "': the robot has " + std::to_string(num_joints) + " joints");
  }
}

double Number(const std::string& path, int line, const std::pair<std::string, int>& field,
              const std::string& column) {
  std::size_t used = 0;
  double v = std::numeric_limits<double>::quiet_NaN();
  try {
    v = std::stod(field.first, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (field.first.empty() || used != field.first.size() || !std::isfinite(v)) {
    Bad(path, line, field.second,
        "column " + column + ": '" + field.first + "' is not a finite number");
  }
  return v;
}

}  // namespace

LoggedTrajectory ReadStepsCsv(const std::string& path, int num_joints) {
  CheckInputFile(path, kMaxStepsFileBytes, "kMaxStepsFileBytes");
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the steps file");
  std::string line;
  if (!std::getline(in, line)) throw std::invalid_argument(path + ": empty (no header)");
  CheckHeader(path, line, num_joints);
  const std::vector<std::string> names = ExpectedColumns(num_joints);
  LoggedTrajectory log;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty() || line == "\r") continue;
    const auto fields = Fields(line, names.size());
    if (fields.size() < names.size()) {
      Bad(path, number, 0,
          "expected at least " + std::to_string(names.size()) + " fields (t, x, y, yaw, q1..q" +
              std::to_string(num_joints) + "), got " + std::to_string(fields.size()));
    }
    std::vector<double> v(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) v[i] = Number(path, number, fields[i], names[i]);
    if (!log.t.empty() && !(v[0] > log.t.back())) {
      Bad(path, number, fields[0].second,
          "t = " + fields[0].first +
              " does not increase (previous row: " + std::to_string(log.t.back()) + ")");
    }
    ChainConfiguration c;
    c.x = v[1];
    c.y = v[2];
    c.yaw = v[3];
    c.q = Eigen::Map<const Eigen::VectorXd>(v.data() + 4, num_joints);
    log.t.push_back(v[0]);
    log.configs.push_back(std::move(c));
  }
  if (log.t.empty()) throw std::invalid_argument(path + ": no rows after the header");
  return log;
}

AuditResult AuditTrajectory(const RobotModel& robot, const std::vector<WorldBox>& obstacles,
                            const LoggedTrajectory& log, const GroundTruthOptions& options) {
  if (log.t.size() != log.configs.size() || log.t.empty()) {
    throw std::invalid_argument("AuditTrajectory: expected as many times as configurations (> 0)");
  }
  const GroundTruth truth(robot, options);
  AuditResult out;
  out.rows = static_cast<int>(log.t.size());
  out.warnings = truth.warnings();
  out.allowed_pairs = truth.allowed_pairs();
  out.min_clearance = std::numeric_limits<double>::infinity();
  // (kind, link, other) → the last interval in which that pair was in contact.
  std::map<std::tuple<std::string, std::string, std::string>, std::size_t> last;
  const std::size_t intervals = std::max<std::size_t>(1, log.t.size() - 1);
  for (std::size_t i = 0; i < intervals; ++i) {
    const std::size_t j = std::min(i + 1, log.t.size() - 1);
    const Motion m = LinearMotion(log.configs[i], log.t[i], log.configs[j], log.t[j]);
    const ClearanceReport r = truth.CheckMotion(m, obstacles);
    out.checked_intervals += r.intervals;
    out.min_clearance = std::min(out.min_clearance, r.min_clearance);
    for (const Contact& c : r.contacts) {
      const auto key = std::make_tuple(c.kind, c.link, c.other);
      const auto it = last.find(key);
      if (it == last.end() || it->second + 1 < i) out.contacts.push_back(c);
      last[key] = i;
    }
  }
  return out;
}

AuditResult AuditScenarioLog(const Scenario& scenario, const std::string& steps_csv) {
  RobotLoadOptions lo;
  lo.tip = scenario.robot_tip;
  lo.sidecar = scenario.robot_sidecar;
  const RobotModel robot = LoadRobotModel(scenario.robot_urdf, lo);
  const LoggedTrajectory log = ReadStepsCsv(steps_csv, robot.num_joints());
  GroundTruthOptions options;
  options.min_samples = scenario.simulation.substeps;
  return AuditTrajectory(robot, scenario.obstacles, log, options);
}

}  // namespace spatialchain
