// spatialchain alpha: the scaling factor α of one link shape in a free region, its active face
// and gradient, by the closed form and/or the SOS programs (CSDP, DSDP), with timings.
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.h"
#include "json_io.h"
#include "number_list.h"
#include "region_json.h"
#include "spatialchain/sos/alpha.h"
#include "spatialchain/sos/region.h"

namespace spatialchain::cli {
namespace {

struct AlphaArgs {
  std::string shape;
  std::string origin;
  std::string region;
  std::string pose;
  std::string methods = "closed";
  int degree = 0;
  bool json = false;
};

// x,y,z,qx,qy,qz,qw → pose coordinates (quaternion normalised; must be nearly unit).
Eigen::VectorXd ParsePose(const std::string& text, const std::string& option) {
  const auto v = ParseNumberList(text, 7, option, "x,y,z,qx,qy,qz,qw");
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(v.data(), 7);
  const double n = x.tail<4>().norm();
  if (std::abs(n - 1.0) > 1e-3) {
    throw UsageError(
        fmt::format("{}: expected a unit quaternion qx,qy,qz,qw, got norm {:.6g}", option, n));
  }
  x.tail<4>() /= n;
  return x;
}

ConvexRegion ReadRegion(const std::string& path) {
  try {
    return json_io::ReadRegionJson(path);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

struct MethodResult {
  std::string method;
  AlphaResult result;
  double us = 0.0;  // mean time per evaluation (value + gradient)
};

MethodResult Measure(const AlphaModel& model, const ConvexRegion& region,
                     const Eigen::VectorXd& pose) {
  MethodResult out;
  out.method = AlphaMethodName(model.options());
  out.result = model.Evaluate(region, pose);
  // Repeat until 20 ms have passed (closed form: many thousand runs; SOS: a few).
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  long n = 0;
  double elapsed = 0.0;
  double last = 0.0;
  do {
    last = model.Evaluate(region, pose).alpha;
    ++n;
    elapsed = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  } while (elapsed < 2e4 && n < 1000000);
  out.us = elapsed / static_cast<double>(n);
  // The evaluations are deterministic; using the result also keeps the loop from vanishing.
  if (last != out.result.alpha && !(std::isnan(last) && std::isnan(out.result.alpha))) {
    throw std::runtime_error(fmt::format("{}: alpha changed between evaluations ({} vs {})",
                                         out.method, out.result.alpha, last));
  }
  return out;
}

void Run(const AlphaArgs& a) {
  Shape shape = Shape::Sphere(1.0);
  try {
    shape = Shape::Parse(a.shape);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--shape: ") + e.what());
  }
  PlacedShape placed{"link", "--shape", shape, Eigen::Isometry3d::Identity()};
  if (!a.origin.empty()) {
    const Eigen::VectorXd o = ParsePose(a.origin, "--shape-origin");
    placed.origin =
        Eigen::Translation3d(o.head<3>()) * Eigen::Quaterniond(o[6], o[3], o[4], o[5]).normalized();
  }
  const ConvexRegion region = ReadRegion(a.region);
  const Eigen::VectorXd pose = ParsePose(a.pose, "--pose");

  std::vector<AlphaOptions> methods;
  std::stringstream ss(a.methods);
  std::string name;
  while (std::getline(ss, name, ',')) {
    try {
      AlphaOptions o = ParseAlphaMethod(name);
      o.sos.degree = a.degree;
      std::string why;
      if (!o.IsValid(&why)) throw std::invalid_argument(why);
      methods.push_back(o);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--method: ") + e.what());
    }
  }
  if (methods.empty()) throw UsageError("--method: expected closed, sos-csdp or sos-dsdp");
  SosOptions degree_check;
  degree_check.degree = a.degree;
  std::string why;
  if (!degree_check.IsValid(&why)) throw UsageError("--degree: " + why);

  std::vector<MethodResult> results;
  for (const AlphaOptions& o : methods) {
    std::unique_ptr<AlphaModel> model;
    try {
      model = std::make_unique<AlphaModel>(std::vector<PlacedShape>{placed}, o);
    } catch (const std::invalid_argument& e) {
      throw UsageError(fmt::format("--method {}: {}", AlphaMethodName(o), e.what()));
    }
    results.push_back(Measure(*model, region, pose));
  }

  if (a.json) {
    nlohmann::ordered_json j;
    j["shape"] = shape.Spec();
    j["faces"] = region.num_faces();
    j["center"] = {region.center.x(), region.center.y(), region.center.z()};
    j["results"] = nlohmann::ordered_json::array();
    for (const auto& r : results) {
      nlohmann::ordered_json e;
      e["method"] = r.method;
      e["status"] = AlphaStatusName(r.result.status);
      e["alpha"] = r.result.alpha;
      e["active_face"] = r.result.active_face;
      e["gradient"] = std::vector<double>(r.result.gradient.data(), r.result.gradient.data() + 6);
      e["us"] = r.us;
      if (!r.result.message.empty()) e["message"] = r.result.message;
      j["results"].push_back(e);
    }
    std::cout << j.dump() << "\n";
  } else {
    std::cout << fmt::format("shape {} in {} ({} faces, centre ({:.6f}, {:.6f}, {:.6f}))\n",
                             shape.Spec(), a.region, region.num_faces(), region.center.x(),
                             region.center.y(), region.center.z());
    std::cout << fmt::format("{:<10} {:>14} {:>5} {:>17} {:>12}\n", "method", "alpha", "face",
                             "status", "us/eval");
    for (const auto& r : results) {
      std::cout << fmt::format("{:<10} {:>14.9f} {:>5} {:>17} {:>12.3f}\n", r.method,
                               r.result.alpha, r.result.active_face,
                               AlphaStatusName(r.result.status), r.us);
      const auto& g = r.result.gradient;
      std::cout << fmt::format(
          "  gradient dp ({:+.6f}, {:+.6f}, {:+.6f})  dtheta ({:+.6f}, "
          "{:+.6f}, {:+.6f})\n",
          g[0], g[1], g[2], g[3], g[4], g[5]);
      if (!r.result.message.empty()) std::cout << "  " << r.result.message << "\n";
    }
  }
  for (const auto& r : results) {
    if (r.result.status == AlphaStatus::kSdpFailed) {
      throw std::runtime_error(fmt::format("alpha by {} failed: {}", r.method, r.result.message));
    }
  }
}

void Setup(CLI::App& top) {
  auto args = std::make_shared<AlphaArgs>();
  CLI::App* cmd = top.add_subcommand(
      "alpha",
      "Scaling factor alpha of a link shape in a free region (alpha <= 1: inside), its active "
      "face and gradient [dp (world); dtheta (body)], by the closed form and/or SOS programs");
  cmd->add_option("--shape", args->shape,
                  "box:a,b,c (half-extents) | sphere:r | cylinder:r,length | capsule:r,length | "
                  "ellipsoid:a,b,c | superellipsoid:a,b,c,p | polytope:x,y,z;x,y,z;...")
      ->required();
  cmd->add_option("--shape-origin", args->origin,
                  "Shape frame in the link body frame x,y,z,qx,qy,qz,qw (default identity)");
  cmd->add_option("--region", args->region,
                  "Region JSON as written by `spatialchain region --json` (A, b, optional "
                  "center; default centre: the polytope centroid)")
      ->required();
  cmd->add_option("--pose", args->pose, "Link body pose x,y,z,qx,qy,qz,qw (world)")->required();
  cmd->add_option("--method", args->methods, "Comma-separated: closed, sos-csdp, sos-dsdp")
      ->capture_default_str();
  cmd->add_option("--degree", args->degree,
                  "SOS certificate degree (0 = lowest admissible: LP for polytopes, 2 for "
                  "ellipsoids, p for superellipsoids)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json,
                "Print {\"results\": [{\"method\", \"status\", \"alpha\", \"active_face\", "
                "\"gradient\", \"us\"}]}");
  cmd->callback([args] { Run(*args); });
}

}  // namespace

SC_REGISTER_COMMAND(alpha, "alpha", Setup);

}  // namespace spatialchain::cli
