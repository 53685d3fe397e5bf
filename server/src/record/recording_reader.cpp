#include <zlib.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "arena/record/recording.h"
#include "recording_format.h"

namespace arena {

namespace {

using nlohmann::json;

// one line without its newline; false at the end; `complete` false when the file ended inside it
bool ReadLine(gzFile gz, std::string& line, bool& complete) {
  line.clear();
  char buffer[1 << 16];
  while (gzgets(gz, buffer, sizeof buffer)) {
    line += buffer;
    if (!line.empty() && line.back() == '\n') {
      line.pop_back();
      complete = true;
      return true;
    }
  }
  complete = false;
  return !line.empty();
}

void ParseTick(const json& j, const std::vector<CrumbMark>& previous, double tick_s, Snapshot& s) {
  s.tick = j.at("k").get<int64_t>();
  s.time_s = s.tick * tick_s;  // as World::time_s
  for (const json& r : j.at("r")) {
    if (r.size() != 10) throw std::runtime_error("a robot needs 10 values");
    RobotSnapshot rs;
    rs.position_m = Vec2(r[0].get<double>(), r[1].get<double>());
    rs.angle_rad = r[2].get<double>();
    rs.estimate_m = Vec2(r[3].get<double>(), r[4].get<double>());
    rs.estimate_rad = r[5].get<double>();
    rs.demand_speed_mps = r[6].get<double>();
    rs.demand_turn_radps = r[7].get<double>();
    const int flags = r[8].get<int>();
    rs.loaded = flags & kRobotLoaded;
    rs.stalled = flags & kRobotStalled;
    rs.broken = flags & kRobotBroken;
    rs.deliveries = r[9].get<int>();
    s.robots.push_back(rs);
  }
  // the crumbs: the last tick's, less those gone, plus the new ones
  std::vector<bool> gone(previous.size(), false);
  for (const json& i : j.at("cd")) {
    const auto index = i.get<size_t>();
    if (index >= previous.size()) throw std::runtime_error("crumb index out of range");
    gone[index] = true;
  }
  for (size_t i = 0; i < previous.size(); ++i)
    if (!gone[i]) s.crumbs.push_back(previous[i]);
  for (const json& c : j.at("ca")) {
    if (c.size() != 3) throw std::runtime_error("a crumb needs 3 values");
    s.crumbs.push_back({Vec2(c[0].get<double>(), c[1].get<double>()), c[2].get<double>()});
  }
  s.deliveries = j.at("d").get<int>();
  if (j.contains("fg")) s.first_goal_s = j["fg"].get<double>();
  if (j.contains("fr")) s.first_goal_robot = j["fr"].get<int>();
}

}  // namespace

Recording ReadRecording(const std::filesystem::path& path) {
  gzFile gz = gzopen(path.c_str(), "rb");
  if (!gz) throw std::runtime_error(path.string() + ": cannot open recording");
  struct Closer {
    gzFile gz;
    ~Closer() { gzclose(gz); }
  } closer{gz};
  gzbuffer(gz, 1 << 17);
  Recording rec;
  std::string line;
  bool complete = false;
  int64_t number = 0;
  const std::vector<CrumbMark> none;
  while (ReadLine(gz, line, complete)) {
    ++number;
    json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      // a killed run's last line may be cut anywhere
      if (!complete) {
        rec.truncated = true;
        break;
      }
      throw std::runtime_error(path.string() + ": line " + std::to_string(number) + ": not a JSON object");
    }
    try {
      if (number == 1) {
        record::ParseHeader(j, rec.def, rec.info);
      } else if (j.contains("end")) {
        rec.end_reason = j["end"].get<std::string>();
        break;
      } else {
        Snapshot s;
        ParseTick(j, rec.ticks.empty() ? none : rec.ticks.back().crumbs, rec.def.physics.tick_s, s);
        rec.ticks.push_back(std::move(s));
      }
    } catch (const std::exception& e) {
      throw std::runtime_error(path.string() + ": line " + std::to_string(number) + ": " + e.what());
    }
  }
  if (number == 0) throw std::runtime_error(path.string() + ": empty recording");
  if (!rec.end_reason) rec.truncated = true;
  return rec;
}

size_t TickIndex(const Recording& recording, int64_t tick) {
  const auto it = std::upper_bound(recording.ticks.begin(), recording.ticks.end(), tick,
                                   [](int64_t t, const Snapshot& s) { return t < s.tick; });
  return it == recording.ticks.begin() ? 0 : size_t(it - recording.ticks.begin()) - 1;
}

}  // namespace arena
