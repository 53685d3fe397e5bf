// Laser, 5 Hz: kLaserBeams ranges from -90 to +90 degrees to the nearest wall or robot, up to
// kLaserMax_m (Table 1).
#include <algorithm>

#include "units.h"

namespace arena::sensors {

namespace {

void Update(const SensorContext& ctx, int robot, SensorReading& s) {
  const RobotState& r = ctx.robots[robot];
  ctx.ranger.Nearby(r.position_m, kLaserMax_m, robot, ctx.nearby);
  s.laser_m.resize(kLaserBeams);
  ctx.ranger.CastFan(r.position_m, r.angle_rad, protocol::kLaserFirst_rad, protocol::kLaserStep_rad, kLaserBeams,
                     kLaserMax_m, s.laser_m.data(), ctx.nearby);
}

void Publish(const SensorReading& s, protocol::Sensor& m) {
  m.laser_m.emplace();
  std::copy(s.laser_m.begin(), s.laser_m.end(), m.laser_m->begin());
}

}  // namespace

const SensorUnit kLaser{.id = SensorId::kLaser,
                        .name = "laser",
                        .period_ticks = kSlowSensorPeriod,
                        .ranges = true,
                        .range_m = kLaserMax_m,
                        .fresh = &SensorReading::laser_fresh,
                        .update = EachRobot<Update>,
                        .publish = Publish};

}  // namespace arena::sensors
