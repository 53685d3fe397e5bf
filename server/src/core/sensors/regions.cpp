// Region detectors, 5 Hz: detector i reads whether the robot's true position lies in zone i.
#include "units.h"

namespace arena::sensors {

namespace {

void Update(const SensorContext& ctx, int robot, SensorReading& s) {
  const Vec2& p = ctx.robots[robot].position_m;
  const std::vector<ZoneDef>& zones = ctx.def.zones;
  for (int z = 0; z < kRegionCount; ++z) s.regions[z] = z < int(zones.size()) && zones[z].rect.Contains(p);
}

void Publish(const SensorReading& s, protocol::Sensor& m) { m.regions.emplace(s.regions); }

}  // namespace

const SensorUnit kRegions{.id = SensorId::kRegions,
                          .name = "regions",
                          .period_ticks = kSlowSensorPeriod,
                          .fresh = &SensorReading::regions_fresh,
                          .update = EachRobot<Update>,
                          .publish = Publish};

}  // namespace arena::sensors
