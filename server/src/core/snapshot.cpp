#include "arena/core/snapshot.h"

#include "arena/core/world.h"

namespace arena {

Snapshot TakeSnapshot(const World& world, std::span<const CrumbMark> crumbs) {
  Snapshot s;
  s.tick = world.tick();
  s.time_s = world.time_s();
  s.robots.reserve(world.robot_count());
  for (int i = 0; i < world.robot_count(); ++i) {
    const RobotState& r = world.robot(i);
    s.robots.push_back({r.position_m, r.angle_rad, r.reading.position_m, r.reading.heading_rad, r.demand_speed_mps,
                        r.demand_turn_radps, r.loaded, r.stalled, r.broken, r.deliveries});
  }
  s.crumbs.assign(crumbs.begin(), crumbs.end());
  s.deliveries = world.task().deliveries;
  s.first_goal_s = world.task().first_goal_s;
  s.first_goal_robot = world.task().first_goal_robot;
  return s;
}

}  // namespace arena
