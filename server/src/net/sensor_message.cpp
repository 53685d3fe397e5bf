#include "sensor_message.h"

#include <algorithm>

namespace arena::net {

protocol::Sensor MakeSensor(const World& world, int robot, protocol::Mode mode,
                            std::span<const protocol::DatagramId> due) {
  const RobotState& r = world.robot(robot);
  const SensorReading& s = r.reading;
  const SensorSet& carry = world.def().robots.sensors;
  protocol::Sensor m;
  m.robot = robot;
  m.tick = s.tick;
  m.time_s = s.time_s;
  if (carry.position) m.position_m = std::array<double, 2>{s.position_m.x(), s.position_m.y()};
  if (carry.compass) m.heading_rad = s.heading_rad;
  if (carry.odometry) {
    m.speed_mps = s.speed_mps;
    m.turn_rate_radps = s.turn_rate_radps;
  }
  if (carry.sonar) m.sonar_m.emplace(s.sonar_m);
  // laser and regions run at 5 Hz: only a fresh reading is sent
  if (s.laser_fresh) {
    m.laser_m.emplace();
    std::copy(s.laser_m.begin(), s.laser_m.end(), m.laser_m->begin());
  }
  if (s.regions_fresh) m.regions.emplace(s.regions);
  if (carry.landmarks) {
    m.home_bearing_rad = s.home_bearing_rad;
    m.goal_bearing_rad = s.goal_bearing_rad;
  }
  m.loaded = r.loaded;
  m.stalled = r.stalled;
  m.deliveries = r.deliveries;
  if (mode == protocol::Mode::kLockstep) m.crumbs_due.emplace(due.begin(), due.end());
  return m;
}

}  // namespace arena::net
