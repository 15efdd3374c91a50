// DecodeReplay: the inverse of EncodeReplay (tests, and the report's checks of its input).
#include "replay_decode.h"

#include <stdexcept>

#include <nlohmann/json.hpp>

#include "replay_streams.h"
#include "spatialchain/report/replay.h"

namespace spatialchain::report {
namespace {

using nlohmann::json;

ReplayPose PoseFrom(const json& j) {
  ReplayPose p;
  p.p = j.at("p").get<Vec3>();
  p.q = j.at("q").get<std::array<double, 4>>();
  return p;
}

void Need(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("replay.json: " + what);
}

template <typename T>
const std::vector<T>& Sized(const std::vector<T>& v, std::size_t n, const char* name) {
  Need(v.size() == n, std::string("stream ") + name + " has " + std::to_string(v.size()) +
                          " values, expected " + std::to_string(n));
  return v;
}

void ReadStatic(const json& j, ReplayData* d) {
  d->scenario = j.value("scenario", "");
  d->robot = j.value("robot", "");
  d->dt = j.at("dt").get<double>();
  d->margin = j.value("margin", 0.0);
  for (const auto& l : j.at("links")) {
    ReplayLink link;
    link.name = l.at("name").get<std::string>();
    for (const auto& s : l.at("shapes")) {
      ReplayShape shape;
      shape.kind = s.at("kind").get<std::string>();
      shape.size = s.at("size").get<Vec3>();
      shape.radius = s.at("radius").get<double>();
      shape.length = s.at("length").get<double>();
      shape.vertices = s.at("vertices").get<std::vector<Vec3>>();
      shape.origin = PoseFrom(s.at("origin"));
      link.shapes.push_back(shape);
    }
    d->links.push_back(link);
  }
  for (const auto& o : j.at("obstacles")) {
    d->obstacles.push_back({o.at("center").get<Vec3>(), o.at("half_extents").get<Vec3>(),
                            o.at("yaw").get<double>(), o.at("velocity").get<Vec3>(),
                            o.value("label", "")});
  }
  d->reference = j.at("reference").get<std::vector<Vec3>>();
}

// The stored region sets, placed on their ticks (the other ticks get none).
void ReadRegions(StreamSet* s, std::size_t nl, const Vec3& origin, double q, ReplayData* d) {
  const auto& ticks = s->u32("region_ticks");
  const auto& counts = Sized(s->u16("region_counts"), 2 * ticks.size() * nl, "region_counts");
  const auto& rv = s->i16("region_vertices");
  const auto& rt = s->u16("region_triangles");
  std::size_t v = 0, tr = 0;
  for (std::size_t r = 0; r < ticks.size(); ++r) {
    Need(ticks[r] < d->frames.size(), "region tick out of range");
    auto& regions = d->frames[ticks[r]].regions;
    regions.resize(nl);
    for (std::size_t l = 0; l < nl; ++l) {
      const std::size_t nv = counts[2 * (r * nl + l)], nt = counts[2 * (r * nl + l) + 1];
      Need(3 * (v + nv) <= rv.size() && 3 * (tr + nt) <= rt.size(), "region streams too short");
      for (std::size_t k = 0; k < nv; ++k) {
        const std::size_t b = 3 * (v + k);
        regions[l].vertices.push_back(
            {origin[0] + q * rv[b], origin[1] + q * rv[b + 1], origin[2] + q * rv[b + 2]});
      }
      for (std::size_t k = 0; k < nt; ++k) {
        const std::size_t b = 3 * (tr + k);
        Need(rt[b] < nv && rt[b + 1] < nv && rt[b + 2] < nv, "region triangle out of range");
        regions[l].faces.push_back({rt[b], rt[b + 1], rt[b + 2]});
      }
      v += nv;
      tr += nt;
    }
  }
}

}  // namespace

json ParseReplayJson(const std::string& text) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("replay.json: not JSON: ") + e.what());
  }
}

ReplayData DecodeReplay(const std::string& text, ReplayStats* stats) {
  return DecodeReplayJson(ParseReplayJson(text), text.size(), stats);
}

ReplayData DecodeReplayJson(const json& j, std::size_t bytes, ReplayStats* stats) {
  Need(j.is_object(), "expected a JSON object, got " + std::string(j.type_name()));
  Need(j.value("format", "") == "spatialchain-replay", "format is not spatialchain-replay");
  Need(j.value("version", 0) == 1, "unsupported version " + j.value("version", json()).dump());
  ReplayData d;
  ReplayStats st;
  try {
    ReadStatic(j, &d);
    StreamSet s = StreamSet::FromJson(j.at("streams"));
    const std::size_t n = j.at("ticks").get<std::size_t>(), nl = d.links.size();
    const Vec3 origin = j.at("grid").at("origin").get<Vec3>();
    const double q = j.at("grid").at("quantum").get<double>();
    auto world = [&](const std::vector<std::int16_t>& v, std::size_t k) {
      return Vec3{origin[0] + q * v[k], origin[1] + q * v[k + 1], origin[2] + q * v[k + 2]};
    };
    const auto& t = Sized(s.f32("t"), n, "t");
    const auto& poses = Sized(s.f32("poses"), 7 * n * nl, "poses");
    const auto& carrot = Sized(s.f32("carrot"), 3 * n, "carrot");
    const auto& clearance = Sized(s.f32("clearance"), n, "clearance");
    const auto& contact = Sized(s.u8("contact"), n, "contact");
    const auto& closest = Sized(s.i16("closest"), 2 * n, "closest");
    const auto& cloud_count = Sized(s.u16("cloud_count"), n, "cloud_count");
    const auto& cloud = s.i16("cloud");
    std::size_t c = 0;
    d.frames.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      ReplayFrame& f = d.frames[i];
      f.t = t[i];
      for (std::size_t l = 0; l < nl; ++l) {
        const float* p = &poses[7 * (i * nl + l)];
        f.link_poses.push_back({{p[0], p[1], p[2]}, {p[3], p[4], p[5], p[6]}});
      }
      f.carrot = {carrot[3 * i], carrot[3 * i + 1], carrot[3 * i + 2]};
      f.clearance = clearance[i];
      f.contact = contact[i] != 0;
      f.closest_link = closest[2 * i];
      f.closest_obstacle = closest[2 * i + 1];
      Need(3 * (c + cloud_count[i]) <= cloud.size(), "stream cloud is too short");
      for (int k = 0; k < cloud_count[i]; ++k, ++c) f.cloud.push_back(world(cloud, 3 * c));
    }
    Need(3 * c == cloud.size(), "stream cloud is too long");
    ReadRegions(&s, nl, origin, q, &d);
    st.bytes = bytes;
    st.region_stride = j.at("region_stride").get<int>();
    st.cloud_bound = j.at("cloud_bound").get<int>();
    st.region_frames = static_cast<int>(s.u32("region_ticks").size());
    st.quantum = q;
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("replay.json: ") + e.what());
  }
  if (stats) *stats = st;
  return d;
}

}  // namespace spatialchain::report
