#include "sensor_message.h"

#include <gtest/gtest.h>

#include "net_test_world.h"

namespace arena::net {
namespace {

using protocol::DatagramId;
using protocol::Mode;

TEST(SensorMessage, CarriesTheReadingOfTheRobot) {
  World world(testing::NetRoom(3), 7);
  world.Step();
  const protocol::Sensor m = MakeSensor(world, 2, Mode::kRealtime, {});
  const SensorReading& s = world.reading(2);
  EXPECT_EQ(m.robot, 2);
  EXPECT_EQ(m.tick, world.tick());
  EXPECT_DOUBLE_EQ(m.time_s, world.time_s());
  ASSERT_TRUE(m.position_m);
  EXPECT_DOUBLE_EQ((*m.position_m)[0], s.position_m.x());
  EXPECT_DOUBLE_EQ((*m.position_m)[1], s.position_m.y());
  ASSERT_TRUE(m.heading_rad);
  EXPECT_DOUBLE_EQ(*m.heading_rad, s.heading_rad);
  ASSERT_TRUE(m.sonar_m);
  EXPECT_EQ(*m.sonar_m, s.sonar_m);
  ASSERT_TRUE(m.home_bearing_rad);
  EXPECT_DOUBLE_EQ(*m.home_bearing_rad, s.home_bearing_rad);
  EXPECT_EQ(m.deliveries, 0);
  EXPECT_FALSE(m.crumbs_due) << "realtime sensor messages carry no due set";
}

TEST(SensorMessage, LeavesOutTheSensorsTheWorldDoesNotCarry) {
  World world(testing::NetRoom(1, "[position, compass]"), 7);
  world.Step();
  const protocol::Sensor m = MakeSensor(world, 0, Mode::kRealtime, {});
  EXPECT_TRUE(m.position_m);
  EXPECT_TRUE(m.heading_rad);
  EXPECT_FALSE(m.speed_mps);
  EXPECT_FALSE(m.turn_rate_radps);
  EXPECT_FALSE(m.sonar_m);
  EXPECT_FALSE(m.laser_m);
  EXPECT_FALSE(m.regions);
  EXPECT_FALSE(m.home_bearing_rad);
  EXPECT_FALSE(m.goal_bearing_rad);
}

TEST(SensorMessage, SendsTheSlowSensorsOnlyWhenFresh) {
  World world(testing::NetRoom(1), 7);
  bool seen_fresh = false, seen_stale = false;
  for (int i = 0; i < 4; ++i) {
    world.Step();
    const protocol::Sensor m = MakeSensor(world, 0, Mode::kRealtime, {});
    const SensorReading& s = world.reading(0);
    EXPECT_EQ(m.laser_m.has_value(), s.laser_fresh) << "tick " << world.tick();
    EXPECT_EQ(m.regions.has_value(), s.regions_fresh) << "tick " << world.tick();
    if (m.laser_m) {
      EXPECT_FLOAT_EQ(float((*m.laser_m)[180]), s.laser_m[180]);
    }
    (s.laser_fresh ? seen_fresh : seen_stale) = true;
  }
  EXPECT_TRUE(seen_fresh);
  EXPECT_TRUE(seen_stale);
}

TEST(SensorMessage, LockstepCarriesTheDueSetInItsOrder) {
  World world(testing::NetRoom(2), 7);
  world.Step();
  const std::vector<DatagramId> due = {{0, 3}, {1, 0}, {1, 1}};
  const protocol::Sensor m = MakeSensor(world, 1, Mode::kLockstep, due);
  ASSERT_TRUE(m.crumbs_due);
  EXPECT_EQ(*m.crumbs_due, due);
  const protocol::Sensor none = MakeSensor(world, 1, Mode::kLockstep, {});
  ASSERT_TRUE(none.crumbs_due) << "lockstep always says what is due, even nothing";
  EXPECT_TRUE(none.crumbs_due->empty());
}

}  // namespace
}  // namespace arena::net
