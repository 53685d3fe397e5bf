// Landmarks, 10 Hz: bearings to the home and goal zone centres from the true pose (section 5.1).
#include <cmath>

#include "units.h"

namespace arena::sensors {

namespace {

void Update(const SensorContext& ctx, int robot, SensorReading& s) {
  const RobotState& r = ctx.robots[robot];
  auto bearing = [&](int zone) {
    if (zone < 0) return 0.0;
    const Vec2 d = ctx.def.zones[zone].rect.Center() - r.position_m;
    return WrapAngle(std::atan2(d.y(), d.x()) - r.angle_rad);
  };
  s.home_bearing_rad = bearing(ctx.home_zone);
  s.goal_bearing_rad = bearing(ctx.goal_zone);
}

void Publish(const SensorReading& s, protocol::Sensor& m) {
  m.home_bearing_rad = s.home_bearing_rad;
  m.goal_bearing_rad = s.goal_bearing_rad;
}

}  // namespace

const SensorUnit kLandmarks{
    .id = SensorId::kLandmarks, .name = "landmarks", .update = EachRobot<Update>, .publish = Publish};

}  // namespace arena::sensors
