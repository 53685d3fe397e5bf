#include "recording_format.h"

#include <stdexcept>

#include "arena/core/canvas.h"

namespace arena::record {

using nlohmann::json;

json GridRuns(const OccupancyGrid& grid) {
  json runs = json::array();
  uint8_t current = 0;
  int64_t run = 0;
  for (uint8_t c : grid.cells) {
    const uint8_t v = c ? 1 : 0;
    if (v != current) {
      runs.push_back(run);
      current = v;
      run = 0;
    }
    ++run;
  }
  runs.push_back(run);
  return runs;
}

}  // namespace arena::record

namespace arena {

using nlohmann::json;

json RecordingHeaderJson(const WorldDef& def, const RecordingInfo& info) {
  json zones = json::array();
  for (const ZoneDef& z : def.zones)
    zones.push_back(
        {{"name", z.name}, {"rect", {z.rect.min_m.x(), z.rect.min_m.y(), z.rect.max_m.x(), z.rect.max_m.y()}}});
  const OccupancyGrid& g = def.grid;
  return {{"format", record::kFormatName},
          {"version", kRecordingVersion},
          {"world", info.world_name},
          {"run", info.run_id},
          {"mode", info.mode},
          {"seed", info.seed},
          {"tick_s", def.physics.tick_s},
          {"robots", def.robots.count},
          {"footprint_m", def.robots.footprint_m},
          {"sonar", def.robots.sensors.Has(SensorId::kSonar)},
          {"laser", def.robots.sensors.Has(SensorId::kLaser)},
          {"home_zone", def.home_zone},
          {"goal_zone", def.goal_zone},
          {"zones", zones},
          {"grid",
           {{"width", g.width},
            {"height", g.height},
            {"resolution_m", g.resolution_m},
            {"origin_m", {g.origin_m.x(), g.origin_m.y()}},
            {"runs", record::GridRuns(g)}}}};
}

}  // namespace arena

namespace arena::record {

void ParseHeader(const json& h, WorldDef& def, RecordingInfo& info) {
  if (!h.is_object() || h.value("format", "") != kFormatName) throw std::runtime_error("not an arena recording");
  if (h.at("version").get<int>() != kRecordingVersion)
    throw std::runtime_error("recording version " + h.at("version").dump() + ", this build reads version " +
                             std::to_string(kRecordingVersion));
  info.world_name = h.at("world").get<std::string>();
  info.run_id = h.at("run").get<std::string>();
  info.mode = h.at("mode").get<std::string>();
  info.seed = h.at("seed").get<uint64_t>();
  def.source = info.world_name;
  def.physics.tick_s = h.at("tick_s").get<double>();
  def.robots.count = h.at("robots").get<int>();
  def.robots.footprint_m = h.at("footprint_m").get<double>();
  def.robots.sensors.Set(SensorId::kSonar, h.at("sonar").get<bool>());
  def.robots.sensors.Set(SensorId::kLaser, h.at("laser").get<bool>());
  def.home_zone = h.at("home_zone").get<std::string>();
  def.goal_zone = h.at("goal_zone").get<std::string>();
  for (const json& z : h.at("zones")) {
    const auto r = z.at("rect").get<std::vector<double>>();
    if (r.size() != 4) throw std::runtime_error("zone rect needs 4 numbers");
    def.zones.push_back({z.at("name").get<std::string>(), {Vec2(r[0], r[1]), Vec2(r[2], r[3])}});
  }
  const json& g = h.at("grid");
  OccupancyGrid& grid = def.grid;
  grid.width = g.at("width").get<int>();
  grid.height = g.at("height").get<int>();
  grid.resolution_m = g.at("resolution_m").get<double>();
  const auto origin = g.at("origin_m").get<std::vector<double>>();
  if (origin.size() != 2) throw std::runtime_error("grid origin_m needs 2 numbers");
  grid.origin_m = Vec2(origin[0], origin[1]);
  if (grid.width <= 0 || grid.height <= 0 || grid.width > kMaxGridSide || grid.height > kMaxGridSide ||
      int64_t(grid.width) * grid.height > kMaxGridCells)
    throw std::runtime_error("grid size out of range");
  const size_t cells = size_t(grid.width) * grid.height;
  grid.cells.reserve(cells);
  uint8_t value = 0;
  for (const json& run : g.at("runs")) {
    const auto n = run.get<int64_t>();
    if (n < 0 || grid.cells.size() + n > cells) throw std::runtime_error("grid runs exceed the grid");
    grid.cells.insert(grid.cells.end(), size_t(n), value);
    value ^= 1;
  }
  if (grid.cells.size() != cells) throw std::runtime_error("grid runs do not cover the grid");
}

}  // namespace arena::record
