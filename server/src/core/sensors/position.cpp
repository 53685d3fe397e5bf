// Position estimate (x, y), 10 Hz: the true position plus odometric drift plus Gaussian noise.
#include "units.h"

namespace arena::sensors {

namespace {

void Update(const SensorContext& ctx, int robot, SensorReading& s) {
  const RobotState& r = ctx.robots[robot];
  s.position_m = r.position_m + r.drift_m;
  Rng& rng = ctx.noise[robot];
  if (ctx.position_sigma_m > 0) s.position_m += ctx.position_sigma_m * Vec2(rng.Normal(), rng.Normal());
}

void Publish(const SensorReading& s, protocol::Sensor& m) {
  m.position_m = std::array<double, 2>{s.position_m.x(), s.position_m.y()};
}

}  // namespace

const SensorUnit kPosition{
    .id = SensorId::kPosition, .name = "position", .update = EachRobot<Update>, .publish = Publish};

}  // namespace arena::sensors
