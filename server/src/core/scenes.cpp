#include "arena/core/scenes.h"

#include <cmath>
#include <unordered_map>

#include "arena/core/error.h"
#include "arena/core/rng.h"

namespace arena {

WorldDef ScaledWorld(const OccupancyGrid& base, int robots, int base_robots, uint64_t seed, int map_robots) {
  if (map_robots <= 0) map_robots = robots;
  // side grows with the square root of the robot count: same robots per square metre
  const double scale = std::sqrt(double(map_robots) / base_robots);
  WorldDef def;
  def.source = "scaled world (" + std::to_string(robots) + " robots" +
               (map_robots == robots ? "" : " on a map for " + std::to_string(map_robots)) + ")";
  OccupancyGrid& g = def.grid;
  g.resolution_m = base.resolution_m;
  g.origin_m = Vec2::Zero();
  g.width = std::max(1, int(std::lround(base.width * scale)));
  g.height = std::max(1, int(std::lround(base.height * scale)));
  g.cells.resize(size_t(g.width) * g.height);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) g.cells[size_t(y) * g.width + x] = base.Occupied(x % base.width, y % base.height);
  const double zone = std::min(5.0, 0.25 * std::min(g.width_m(), g.height_m()));
  def.zones.push_back({"home", {Vec2(0, 0), Vec2(zone, zone)}});
  def.zones.push_back({"goal", {Vec2(g.width_m() - zone, g.height_m() - zone), Vec2(g.width_m(), g.height_m())}});

  // random free, non-overlapping poses, checked against neighbours through 1 m buckets
  Rng rng(seed, 77);
  const double reach = 0.5 * def.robots.footprint_m * std::numbers::sqrt2;
  const int margin = int(std::ceil(reach / g.resolution_m)) + 1;
  std::unordered_map<int64_t, std::vector<Vec2>> buckets;
  auto key = [](int bx, int by) { return (int64_t(bx) << 32) ^ uint32_t(by); };
  def.robots.count = robots;
  for (int attempts = 0; int(def.robots.poses.size()) < robots; ++attempts) {
    if (attempts > robots * 1000) throw LoadError(def.source, "cannot place the robots");
    const Vec2 p(rng.Uniform(reach, g.width_m() - reach), rng.Uniform(reach, g.height_m() - reach));
    const double heading = rng.Uniform(-M_PI, M_PI);
    const int cx = int(p.x() / g.resolution_m), cy = int(p.y() / g.resolution_m);
    bool free = true;
    for (int y = cy - margin; y <= cy + margin && free; ++y)
      for (int x = cx - margin; x <= cx + margin && free; ++x) free = !g.Occupied(x, y);
    const int bx = int(p.x()), by = int(p.y());
    for (int y = by - 1; y <= by + 1 && free; ++y)
      for (int x = bx - 1; x <= bx + 1 && free; ++x)
        if (auto it = buckets.find(key(x, y)); it != buckets.end())
          for (const Vec2& q : it->second) free = free && (q - p).norm() > 2 * reach;
    if (!free) continue;
    buckets[key(bx, by)].push_back(p);
    def.robots.poses.emplace_back(p.x(), p.y(), heading);
  }
  return def;
}

}  // namespace arena
