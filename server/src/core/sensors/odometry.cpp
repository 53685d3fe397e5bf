// Odometry, 10 Hz: forward speed and turn rate over the last tick, as the wheel encoders measured them.
#include "units.h"

namespace arena::sensors {

namespace {

void Update(const SensorContext& ctx, int robot, SensorReading& s) {
  const RobotState& r = ctx.robots[robot];
  s.speed_mps = r.encoder_speed_mps;
  s.turn_rate_radps = r.encoder_turn_radps;
}

void Publish(const SensorReading& s, protocol::Sensor& m) {
  m.speed_mps = s.speed_mps;
  m.turn_rate_radps = s.turn_rate_radps;
}

}  // namespace

const SensorUnit kOdometry{
    .id = SensorId::kOdometry, .name = "odometry", .update = EachRobot<Update>, .publish = Publish};

}  // namespace arena::sensors
