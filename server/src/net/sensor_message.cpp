#include "sensor_message.h"

#include "arena/core/sensor_unit.h"

namespace arena::net {

protocol::Sensor MakeSensor(const World& world, int robot, protocol::Mode mode,
                            std::span<const protocol::DatagramId> due) {
  const RobotState& r = world.robot(robot);
  const SensorReading& s = r.reading;
  protocol::Sensor m;
  m.robot = robot;
  m.tick = s.tick;
  m.time_s = s.time_s;
  // every carried sensor's fields, by its unit; a slow one's only when its reading is fresh
  PublishReading(world.def().robots.sensors, s, m);
  m.loaded = r.loaded;
  m.stalled = r.stalled;
  m.deliveries = r.deliveries;
  m.failed = r.failed;
  if (mode == protocol::Mode::kLockstep) m.crumbs_due.emplace(due.begin(), due.end());
  return m;
}

}  // namespace arena::net
