#include <cmath>
#include <filesystem>

#include "arena/core/canvas.h"
#include "arena/core/snapshot.h"
#include "arena/core/world.h"

namespace arena {

namespace {
// home green, goal red, any other zone blue
Color ZoneColor(const WorldDef& def, const ZoneDef& zone) {
  return zone.name == def.home_zone   ? Color{60, 200, 60}
         : zone.name == def.goal_zone ? Color{230, 80, 60}
                                      : Color{90, 120, 230};
}
}  // namespace

void DrawWorld(const World& world, Canvas& canvas, const DrawOptions& options) {
  std::vector<SensorReading> readings;
  if (options.sonar || options.laser)
    for (int i = 0; i < world.robot_count(); ++i) readings.push_back(world.reading(i));
  DrawSnapshot(world.def(), TakeSnapshot(world, options.crumbs), readings, canvas, options);
}

void DrawSnapshot(const WorldDef& def, const Snapshot& snapshot, std::span<const SensorReading> readings,
                  Canvas& canvas, const DrawOptions& options) {
  const bool beams = readings.size() == snapshot.robots.size();
  // free space black and obstacles grey, as in the paper's Figure 3
  canvas.Grid(def.grid, {150, 150, 150}, {0, 0, 0});
  for (const ZoneDef& zone : def.zones) canvas.Rectangle(zone.rect, ZoneColor(def, zone), false);
  // crumbs: short light dashes along the heading they were dropped with
  for (const CrumbMark& crumb : snapshot.crumbs) {
    const Vec2 d = 0.25 * Heading(crumb.heading_rad);
    canvas.Line(crumb.position_m - d, crumb.position_m + d, {210, 210, 210}, 1.0);
  }
  const double half = 0.5 * def.robots.footprint_m;
  for (size_t i = 0; i < snapshot.robots.size(); ++i) {
    const RobotSnapshot& r = snapshot.robots[i];
    const Vec2 fwd = Heading(r.angle_rad), left = Heading(r.angle_rad + M_PI / 2);
    if (beams && options.sonar && def.robots.sensors.Has(SensorId::kSonar))
      for (int b = 0; b < kSonarBeams; ++b)
        canvas.Line(r.position_m, r.position_m + readings[i].sonar_m[b] * Heading(r.angle_rad + kSonarAngles[b]),
                    {40, 90, 160}, 1.0);
    if (beams && options.laser && !readings[i].laser_m.empty())
      for (int b = 0; b < kLaserBeams; b += 4)
        canvas.Line(r.position_m,
                    r.position_m + readings[i].laser_m[b] *
                                       Heading(r.angle_rad + protocol::kLaserFirst_rad + b * protocol::kLaserStep_rad),
                    {120, 40, 40}, 1.0);
    const Vec2 corners[4] = {r.position_m + half * (fwd + left), r.position_m + half * (-fwd + left),
                             r.position_m + half * (-fwd - left), r.position_m + half * (fwd - left)};
    const Color body = r.broken ? Color{120, 120, 120} : r.loaded ? Color{250, 210, 40} : Color{40, 180, 230};
    canvas.Polygon(corners, body, {255, 255, 255});
    canvas.Line(r.position_m, r.position_m + 1.6 * half * fwd, {255, 255, 255}, 1.5);
  }
  // the labels last, so that no crumb or robot hides them
  for (const ZoneDef& zone : def.zones) canvas.Text(zone.rect.min_m + Vec2(0.2, 0.2), zone.name, ZoneColor(def, zone));
  if (!options.caption.empty())
    canvas.Text(def.grid.origin_m + Vec2(0.3, def.grid.height_m() - 1.0), options.caption, {255, 255, 255});
}

std::string WorldName(const WorldDef& def) {
  // the stem, so that a picture never shows the directory of the checkout it was made in
  const std::string stem = std::filesystem::path(def.source).stem().string();
  return stem.empty() ? def.source : stem;
}

namespace {
std::string Caption(const WorldDef& def, double time_s, int deliveries) {
  return WorldName(def) + "  t=" + std::to_string(int(time_s)) + " s  deliveries=" + std::to_string(deliveries);
}
}  // namespace

std::string FinalCaption(const World& world) { return Caption(world.def(), world.time_s(), world.task().deliveries); }

std::string FinalCaption(const WorldDef& def, const Snapshot& snapshot) {
  return Caption(def, snapshot.time_s, snapshot.deliveries);
}

}  // namespace arena
