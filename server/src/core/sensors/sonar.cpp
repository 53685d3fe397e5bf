// Sonar, 10 Hz: kSonarBeams ranges at kSonarAngles to the nearest wall or robot, clamped to
// [kSonarMin_m, kSonarMax_m] (Table 1).
#include <algorithm>

#include "units.h"

namespace arena::sensors {

namespace {

// beam directions: unit vectors in the robot frame, rotated by the heading (no trig per beam)
const std::array<Vec2, kSonarBeams> kDirections = [] {
  std::array<Vec2, kSonarBeams> d;
  for (int b = 0; b < kSonarBeams; ++b) d[b] = Heading(kSonarAngles[b]);
  return d;
}();

void Update(const SensorContext& ctx, int robot, SensorReading& s) {
  const Vec2& origin = ctx.robots[robot].position_m;
  const double c = ctx.squares[robot].cos_a, sn = ctx.squares[robot].sin_a;
  std::array<Vec2, kSonarBeams> dirs;
  for (int b = 0; b < kSonarBeams; ++b) {
    const Vec2& local = kDirections[b];
    dirs[b] = {c * local.x() - sn * local.y(), sn * local.x() + c * local.y()};
  }
  std::array<double, kSonarBeams> range;
  ctx.ranger.CastGrid(origin, dirs, kSonarMax_m, range);
  ctx.ranger.CastTargets(origin, dirs, robot, range);
  for (int b = 0; b < kSonarBeams; ++b) s.sonar_m[b] = std::clamp(range[b], kSonarMin_m, kSonarMax_m);
}

// robot by robot, the next robot's first read of the map already on its way
void UpdateAll(const SensorContext& ctx) {
  const std::span<const int> order = ctx.order;
  for (size_t k = 0; k < order.size(); ++k) {
    if (k + 1 < order.size()) ctx.ranger.Prefetch(ctx.robots[order[k + 1]].position_m);
    Update(ctx, order[k], ctx.robots[order[k]].reading);
  }
}

void Publish(const SensorReading& s, protocol::Sensor& m) { m.sonar_m.emplace(s.sonar_m); }

}  // namespace

const SensorUnit kSonar{.id = SensorId::kSonar,
                        .name = "sonar",
                        .ranges = true,
                        .range_m = kSonarMax_m,
                        .update = UpdateAll,
                        .publish = Publish};

}  // namespace arena::sensors
