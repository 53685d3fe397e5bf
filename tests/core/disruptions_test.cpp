// Robot failures and map events (world file `failures`, `map_events`): exact ticks, the seed, the
// physics and the range sensors.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "arena/core/error.h"
#include "arena/core/world.h"
#include "failures.h"
#include "room_world.h"

namespace arena {
namespace {

using testing::Room;

constexpr int kFront = 3;  // the sonar's 0-degree beam

TEST(Failures, AScheduledRobotFailsAndIsRepairedAtExactTicks) {
  World world(Room("poses: [[2, 2, 0], [2, 5, 0], [2, 8, 0]]",
                   "failures:\n  schedule: [{time_s: 0.5, robots: [1]}]\n  repair_after_s: 1.0\n"),
              1);
  Vec2 held;
  for (int tick = 0; tick <= 25; ++tick) {
    ASSERT_EQ(world.tick(), tick);
    const bool failed = tick >= 5 && tick < 15;
    EXPECT_EQ(world.robot(1).failed, failed) << "tick " << tick;
    EXPECT_FALSE(world.robot(0).failed);
    if (tick == 5) held = world.robot(1).position_m;
    // a failed robot stays where it failed, whatever it is told
    if (failed || tick == 15) {
      EXPECT_EQ(world.robot(1).position_m, held) << "tick " << tick;
    }
    for (int i = 0; i < 3; ++i) EXPECT_EQ(world.SetDemand(i, 1.0, 0.0), !(i == 1 && failed)) << tick;
    world.Step();
  }
  EXPECT_GT(world.robot(1).position_m.x(), held.x() + 0.5) << "repaired, it drives again";
  EXPECT_EQ(world.disruptions().failures, 1);
  EXPECT_EQ(world.disruptions().repairs, 1);
}

TEST(Failures, AFailedRobotIsAFixedObstacleThatSonarSees) {
  // robot 0 drives at robot 1, which failed at the start
  World world(Room("poses: [[2, 5, 0], [5, 5, 0]]", "failures:\n  schedule: [{time_s: 0, robots: [1]}]\n"), 1);
  ASSERT_TRUE(world.robot(1).failed);
  EXPECT_NEAR(world.reading(0).sonar_m[kFront], 3.0 - 0.3, 1e-3) << "the sonar sees its near face";
  const Vec2 held = world.robot(1).position_m;
  for (int tick = 0; tick < 50; ++tick) {
    world.SetDemand(0, 1.0, 0.0);
    world.Step();
  }
  EXPECT_EQ(world.robot(1).position_m, held) << "not pushed";
  EXPECT_NEAR(world.robot(0).position_m.x(), 5.0 - 0.6, 0.05) << "robot 0 is stopped by it";
  EXPECT_TRUE(world.robot(0).stalled);
}

std::vector<std::pair<int64_t, int>> FailureLog(const WorldDef& def, uint64_t seed, int ticks, uint64_t* hash) {
  World world(def, seed);
  std::vector<std::pair<int64_t, int>> log;  // (tick, robot) of each change
  std::vector<bool> was(world.robot_count(), false);
  for (int t = 0; t < ticks; ++t) {
    for (int i = 0; i < world.robot_count(); ++i) {
      if (world.robot(i).failed != was[i]) log.emplace_back(world.tick(), world.robot(i).failed ? i : -1 - i);
      was[i] = world.robot(i).failed;
      world.SetDemand(i, 0.5, 0.3);
    }
    world.Step();
  }
  *hash = world.StateHash();
  return log;
}

TEST(Failures, RandomFailuresComeFromTheSeed) {
  const WorldDef def = Room("count: 10", "failures:\n  mean_time_to_failure_s: 2\n  repair_after_s: 1\n");
  uint64_t a = 0, b = 0, c = 0;
  const auto first = FailureLog(def, 7, 200, &a);
  const auto again = FailureLog(def, 7, 200, &b);
  const auto other = FailureLog(def, 8, 200, &c);
  EXPECT_GT(first.size(), 20u) << "about 10 robots x 20 s / 3 s failures, each with a repair";
  EXPECT_EQ(first, again);
  EXPECT_EQ(a, b);
  EXPECT_NE(first, other);
  EXPECT_NE(a, c);
}

TEST(Failures, AFailureAfterTheEndChangesNothingBeforeIt) {
  // the failure draws have their own generators: start poses, noise and motion are as without the key
  const WorldDef plain_def = Room("count: 5");
  const WorldDef late_def =
      Room("count: 5", "failures:\n  mean_time_to_failure_s: 1e6\n  schedule: [{time_s: 100, robots: [0]}]\n");
  World plain(plain_def, 3), late(late_def, 3);
  for (int t = 0; t < 50; ++t) {
    for (int i = 0; i < 5; ++i) {
      plain.SetDemand(i, 0.5, 0.3);
      late.SetDemand(i, 0.5, 0.3);
    }
    plain.Step();
    late.Step();
  }
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(plain.robot(i).position_m, late.robot(i).position_m);
    EXPECT_EQ(plain.reading(i).position_m, late.reading(i).position_m);
  }
}

TEST(Failures, ExponentialTimesToFailureHaveTheirMean) {
  // 4000 robots' first failure: the sample mean of an exponential is within 4 standard errors
  FailuresDef def;
  def.mean_time_to_failure_s = 30.0;
  const int n = 4000;
  FailureClock clock(def, n, 0.1, 5);
  std::vector<int> fail, repair;
  double sum_s = 0;
  int failed = 0;
  for (int64_t tick = 0; failed < n && tick < 1000000; ++tick) {
    clock.Due(tick, fail, repair);
    EXPECT_TRUE(repair.empty());
    failed += int(fail.size());
    sum_s += double(fail.size()) * tick * 0.1;
  }
  ASSERT_EQ(failed, n);
  const double mean = sum_s / n, se = 30.0 / std::sqrt(n);
  EXPECT_NEAR(mean, 30.0 + 0.05, 4 * se);  // times round up to the next tick: +0.05 s on average
}

TEST(Failures, AFractionOfTheTeamFailsWithinTheSpread) {
  FailuresDef def;
  def.schedule.push_back({.time_s = 10.0, .robots = {}, .fraction = 0.25, .spread_s = 5.0});
  FailureClock clock(def, 20, 0.1, 11);
  std::vector<int> fail, repair, all;
  for (int64_t tick = 0; tick < 400; ++tick) {
    clock.Due(tick, fail, repair);
    for (int i : fail) {
      EXPECT_GE(tick, 100);
      EXPECT_LE(tick, 150);
      all.push_back(i);
    }
  }
  EXPECT_EQ(all.size(), 5u);
  std::ranges::sort(all);
  EXPECT_EQ(std::ranges::unique(all).begin(), all.end()) << "distinct robots";
}

TEST(Failures, BadScheduleKeysAreTypedLoadErrors) {
  EXPECT_THROW(Room("count: 3", "failures:\n  schedule: [{time_s: 1, robots: [3]}]\n"), LoadError);
  EXPECT_THROW(Room("count: 3", "failures:\n  schedule: [{time_s: 1}]\n"), LoadError);
  EXPECT_THROW(Room("count: 3", "failures:\n  schedule: [{time_s: 1, fraction: 1.5}]\n"), LoadError);
  EXPECT_THROW(Room("count: 3", "failures:\n  mean_time_to_failure_s: -1\n"), LoadError);
  EXPECT_THROW(Room("count: 3", "failures:\n  repair: 1\n"), LoadError);
  EXPECT_THROW(Room("count: 3", "radio: {loss: 2}\n"), LoadError);
  EXPECT_THROW(Room("count: 3", "radio: {latency_ticks: 1000}\n"), LoadError);
  EXPECT_THROW(Room("count: 3", "map_events: [{time_s: 1, min_m: [5, 1], max_m: [4, 9]}]\n"), LoadError);
  EXPECT_THROW(Room("count: 3", "map_events: [{time_s: 1, min_m: [5, 1], max_m: [30, 9]}]\n"), LoadError);
  WorldDef def = Room("count: 3");
  OverrideWorldSection(def, "radio", "{loss: 0.5, range_m: 10, latency_ticks: 2}");
  EXPECT_EQ(def.radio.loss, 0.5);
  EXPECT_EQ(def.radio.range_m, 10.0);
  EXPECT_EQ(def.radio.latency_ticks, 2);
  EXPECT_THROW(OverrideWorldSection(def, "robots", "{count: 2}"), LoadError);
  EXPECT_THROW(OverrideWorldSection(def, "failures", "{schedule: [{time_s: 1, robots: [7]}]}"), LoadError);
}

// a door: the cells of x in [6, 7) close at 1.0 s
constexpr const char* kDoor = "map_events: [{time_s: 1.0, min_m: [6, 1], max_m: [7, 9], occupied: true}]\n";

TEST(MapEvents, AClosingDoorBlocksBeamAndBodyFromTheNextTick) {
  World world(Room("poses: [[2, 5, 0]]", kDoor), 1);
  for (int tick = 0; tick < 10; ++tick) {
    EXPECT_EQ(world.reading(0).sonar_m[kFront], 5.0) << "open: nothing within 5 m, tick " << tick;
    world.SetDemand(0, 0.5, 0.0);
    world.Step();
  }
  // tick 10 = 1.0 s: the door is closed in this tick's readings
  EXPECT_EQ(world.pending_map_events(), 0u);
  const double x = world.robot(0).position_m.x();
  EXPECT_NEAR(world.reading(0).sonar_m[kFront], 6.0 - x, 1e-3);
  const int mid = 180;  // the laser's straight-ahead beam (5 Hz: tick 10 is even)
  ASSERT_TRUE(world.reading(0).laser_fresh);
  EXPECT_NEAR(world.reading(0).laser_m[mid], 6.0 - x, 1e-3);
  for (int tick = 0; tick < 200; ++tick) {
    world.SetDemand(0, 1.5, 0.0);
    world.Step();
  }
  EXPECT_NEAR(world.robot(0).position_m.x(), 6.0 - 0.3, 0.05) << "the body stops at the door";
  EXPECT_TRUE(world.robot(0).stalled);
  EXPECT_TRUE(world.def().grid.Occupied(6, 5)) << "the grid the pictures draw";
  EXPECT_EQ(world.disruptions().map_events, 1);
}

TEST(MapEvents, ADoorWaitsUntilNoRobotIsInTheWayAndAnOpeningOneDoesNot) {
  // the robot stands in the doorway at 1.0 s, then leaves it
  World world(Room("poses: [[6.5, 5, 0]]",
                   "map_events:\n"
                   "  - {time_s: 1.0, min_m: [6, 1], max_m: [7, 9], occupied: true}\n"
                   "  - {time_s: 3.0, min_m: [14, 1], max_m: [15, 9], occupied: true}\n"
                   "  - {time_s: 3.0, min_m: [19, 4], max_m: [20, 6], occupied: false}\n"),
              1);
  int closed_at = -1;
  for (int tick = 0; tick < 60; ++tick) {
    if (closed_at < 0 && world.def().grid.Occupied(6, 5)) closed_at = int(world.tick());
    world.SetDemand(0, tick >= 15 ? 1.0 : 0.0, 0.0);  // drives off at 1.5 s
    world.Step();
  }
  // it leaves the door's cells (x >= 7 + 0.3 * sqrt 2) about 0.9 s after starting to drive
  EXPECT_GT(closed_at, 15);
  EXPECT_LT(closed_at, 30);
  EXPECT_FALSE(world.def().grid.Occupied(19, 5)) << "the opening event applied at once";
  EXPECT_FALSE(world.def().grid.Occupied(19, 4));
  EXPECT_TRUE(world.def().grid.Occupied(19, 3));
  EXPECT_EQ(world.pending_map_events(), 0u);
}

}  // namespace
}  // namespace arena
