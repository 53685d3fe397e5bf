// Compass, 10 Hz: the true heading plus Gaussian noise, in (-pi, pi].
#include "units.h"

namespace arena::sensors {

namespace {

void Update(const SensorContext& ctx, int robot, SensorReading& s) {
  s.heading_rad = ctx.robots[robot].angle_rad;
  const double sigma = ctx.def.noise.compass_stddev_rad;
  if (sigma > 0) s.heading_rad = WrapAngle(s.heading_rad + sigma * ctx.noise[robot].Normal());
}

void Publish(const SensorReading& s, protocol::Sensor& m) { m.heading_rad = s.heading_rad; }

}  // namespace

const SensorUnit kCompass{.id = SensorId::kCompass, .name = "compass", .update = EachRobot<Update>, .publish = Publish};

}  // namespace arena::sensors
