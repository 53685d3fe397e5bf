#include "arena/core/sensor_unit.h"

#include <gtest/gtest.h>

#include <set>
#include <type_traits>

#include "arena/core/error.h"
#include "arena/core/world.h"

namespace arena {
namespace {

// a set is built from names only: seven booleans in a row do not make one
static_assert(!std::is_constructible_v<SensorSet, bool, bool, bool, bool, bool, bool, bool>);
static_assert(!std::is_aggregate_v<SensorSet>);

constexpr const char* kRoom = R"(
map:
  ascii: |
    ############
    #..........#
    #..........#
    #..........#
    #..........#
    ############
  resolution_m: 1.0
zones:
  - {name: home, min_m: [1, 1], max_m: [4, 5]}
  - {name: goal, min_m: [8, 1], max_m: [11, 5]}
robots:
  poses: [[2.5, 3, 0], [9.5, 3, 3.14]]
  sensors: [SENSORS]
)";

WorldDef Room(const std::string& sensors) {
  std::string text = kRoom;
  text.replace(text.find("SENSORS"), 7, sensors);
  return ParseWorld(text, ".");
}

TEST(SensorUnits, OneUnitPerSensorIdInIdOrderWithDistinctNames) {
  ASSERT_EQ(SensorUnits().size(), size_t(kSensorCount));
  std::set<std::string_view> names;
  for (int i = 0; i < kSensorCount; ++i) {
    const SensorUnit& unit = *SensorUnits()[i];
    EXPECT_EQ(int(unit.id), i);
    EXPECT_TRUE(names.insert(unit.name).second) << unit.name;
    EXPECT_EQ(FindSensor(unit.name), &unit);
    EXPECT_GE(unit.period_ticks, 1);
    EXPECT_TRUE(unit.update && unit.publish) << unit.name;
    EXPECT_EQ(unit.fresh != nullptr, unit.period_ticks > 1) << unit.name << ": a slow sensor says when it is new";
  }
  EXPECT_EQ(FindSensor("radar"), nullptr);
  EXPECT_EQ(SensorNames(), "position, compass, odometry, sonar, laser, regions, landmarks");
}

TEST(SensorUnits, TheRatesAreTableOnes) {
  EXPECT_EQ(FindSensor("sonar")->period_ticks, 1);
  EXPECT_EQ(FindSensor("laser")->period_ticks, kSlowSensorPeriod);
  EXPECT_EQ(FindSensor("regions")->period_ticks, kSlowSensorPeriod);
  EXPECT_EQ(kSlowSensorPeriod, 2) << "5 Hz at the 10 Hz tick";
}

// World::Step senses a robot while Box2D steps when no solved robot is within range_m (plus a
// square's reach) of it: a ranging unit without its range would be sensed too early
TEST(SensorUnits, EveryRangingUnitHasTheTableOneRange) {
  for (const SensorUnit* unit : SensorUnits()) EXPECT_EQ(unit->ranges, unit->range_m > 0) << unit->name;
  EXPECT_EQ(FindSensor("sonar")->range_m, kSonarMax_m);
  EXPECT_EQ(FindSensor("laser")->range_m, kLaserMax_m);
}

TEST(SensorSet, IsEmptyUnlessNamedAndTheDefaultLeavesTheLaserOff) {
  const SensorSet none;
  const SensorSet all = SensorSet::Default();
  for (const SensorUnit* unit : SensorUnits()) {
    EXPECT_FALSE(none.Has(unit->id)) << unit->name;
    EXPECT_EQ(all.Has(unit->id), unit->id != SensorId::kLaser) << unit->name;
  }
  SensorSet some{SensorId::kSonar};
  some.Set(SensorId::kLaser, true);
  some.Set(SensorId::kSonar, false);
  EXPECT_EQ(some, SensorSet{SensorId::kLaser});
  EXPECT_EQ(RobotsDef{}.sensors, SensorSet::Default());
}

TEST(SensorSet, TheWorldFileListNamesExactlyTheSensorsCarried) {
  const WorldDef def = Room("compass, laser");
  EXPECT_EQ(def.robots.sensors, (SensorSet{SensorId::kCompass, SensorId::kLaser}));
  try {
    Room("compass, radar");
    FAIL() << "an unknown sensor name is an error";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown sensor 'radar' (position, compass, odometry, sonar, laser, "
                                         "regions, landmarks)"),
              std::string::npos)
        << e.what();
  }
}

TEST(PublishReading, FillsTheFieldsOfTheCarriedSensorsOnly) {
  World world(Room("position, sonar, regions"), 7);
  protocol::Sensor m;
  PublishReading(world.def().robots.sensors, world.reading(0), m);  // tick 0: the regions are new
  EXPECT_TRUE(m.position_m && m.sonar_m && m.regions);
  EXPECT_FALSE(m.heading_rad || m.speed_mps || m.turn_rate_radps || m.laser_m || m.home_bearing_rad ||
               m.goal_bearing_rad);
  EXPECT_EQ(*m.sonar_m, world.reading(0).sonar_m);
  EXPECT_TRUE((*m.regions)[0] && !(*m.regions)[1]) << "robot 0 starts at home";
  world.Step();
  protocol::Sensor odd;
  PublishReading(world.def().robots.sensors, world.reading(0), odd);
  EXPECT_TRUE(odd.position_m && odd.sonar_m);
  EXPECT_FALSE(odd.regions) << "the regions read at even ticks only";
}

TEST(PublishReading, EveryUnitWritesItsOwnField) {
  World world(Room("position, compass, odometry, sonar, laser, regions, landmarks"), 7);
  for (const SensorUnit* unit : SensorUnits()) {
    protocol::Sensor m;
    PublishReading(SensorSet{unit->id}, world.reading(0), m);
    const int fields = m.position_m.has_value() + m.heading_rad.has_value() + m.speed_mps.has_value() +
                       m.sonar_m.has_value() + m.laser_m.has_value() + m.regions.has_value() +
                       m.home_bearing_rad.has_value();
    EXPECT_EQ(fields, 1) << unit->name;
  }
  protocol::Sensor m;
  PublishReading(SensorSet::Default(), world.reading(0), m);
  EXPECT_EQ(m.home_bearing_rad.has_value(), m.goal_bearing_rad.has_value());
  EXPECT_NEAR(*m.goal_bearing_rad, 0.0, 1e-9) << "robot 0 faces the goal";
}

}  // namespace
}  // namespace arena
