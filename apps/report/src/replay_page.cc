#include "replay_page.h"

#include <cstddef>
#include <map>
#include <stdexcept>

#include "base64.h"
#include "replay_streams.h"

namespace spatialchain::report {
namespace {

using nlohmann::json;

std::size_t ValueBytes(const std::string& type) {
  static const std::map<std::string, std::size_t> sizes = {
      {"f32", 4}, {"u8", 1}, {"i16", 2}, {"u16", 2}, {"u32", 4}};
  auto it = sizes.find(type);
  if (it == sizes.end()) throw std::invalid_argument("replay stream type '" + type + "'");
  return it->second;
}

// Values of the late streams that tick 0 needs: its cloud and the region set stored at tick 0.
std::map<std::string, std::size_t> FirstTickCounts(const json& streams, std::size_t nl) {
  json index = json::object();
  for (const char* name : {"cloud_count", "region_ticks", "region_counts"}) {
    if (streams.contains(name)) index[name] = streams[name];
  }
  StreamSet s = StreamSet::FromJson(index);
  std::map<std::string, std::size_t> counts;
  const auto& cloud_count = s.u16("cloud_count");
  counts["cloud"] = cloud_count.empty() ? 0 : 3 * cloud_count[0];
  std::size_t verts = 0, tris = 0;
  const auto& ticks = s.u32("region_ticks");
  const auto& rc = s.u16("region_counts");
  if (!ticks.empty() && ticks[0] == 0 && rc.size() >= 2 * nl) {
    for (std::size_t l = 0; l < nl; ++l) {
      verts += rc[2 * l];
      tris += rc[2 * l + 1];
    }
  }
  counts["region_vertices"] = 3 * verts;
  counts["region_triangles"] = 3 * tris;
  return counts;
}

}  // namespace

PageReplay SplitReplayForPage(json replay) {
  PageReplay out;
  json& streams = replay.at("streams");
  const std::map<std::string, std::size_t> first =
      FirstTickCounts(streams, replay.at("links").size());
  json late = json::object();
  for (const auto& [name, count] : first) {
    if (!streams.contains(name)) continue;  // an empty stream is not written at all
    json& st = streams[name];
    const std::string type = st.at("type").get<std::string>();
    const std::size_t total = st.at("count").get<std::size_t>();
    if (count > total) {
      throw std::invalid_argument("replay stream " + name + ": tick 0 needs " +
                                  std::to_string(count) + " values, the stream has " +
                                  std::to_string(total));
    }
    const std::string& whole = st.at("data").get_ref<const std::string&>();
    LateStream stream{name, {}};
    for (std::size_t a = 0; a < whole.size(); a += kLateChunkChars) {
      stream.chunks.push_back(whole.substr(a, kLateChunkChars));
    }
    late[name] = {{"type", type}, {"count", total}, {"chunks", stream.chunks.size()}};
    out.late.push_back(std::move(stream));
    // Decode only the whole 4-character groups that hold tick 0's bytes, not the stream.
    const std::size_t need = count * ValueBytes(type);
    const std::string bytes = Base64Decode(whole.substr(0, (need + 2) / 3 * 4));
    st["count"] = count;
    st["data"] = Base64Encode(bytes.substr(0, need));
  }
  replay["late"] = std::move(late);
  out.early = std::move(replay);
  return out;
}

}  // namespace spatialchain::report
