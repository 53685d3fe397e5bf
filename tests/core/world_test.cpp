#include "arena/core/world.h"

#include <box2d/box2d.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <numbers>
#include <thread>

#include "arena/core/error.h"
#include "arena/core/scenes.h"
#include "room_world.h"

namespace arena {
namespace {

using testing::Room;

// Each robot drives ahead, weaving by `weave` x sin(x), and turns on the spot when its front sonar
// sees something within 1 m: demands that depend on the readings, for the run-equality tests.
void Wander(World& world, int ticks, double weave) {
  for (int t = 0; t < ticks; ++t) {
    for (int i = 0; i < world.robot_count(); ++i) {
      const SensorReading& s = world.reading(i);
      const bool blocked = s.sonar_m[3] < 1.0;
      world.SetDemand(i, blocked ? 0.0 : 1.2, blocked ? 1.5 : weave * std::sin(s.position_m.x()));
    }
    world.Step();
  }
}

TEST(World, RandomStartPosesAreInsideHomeAndDoNotOverlap) {
  WorldDef def = Room("count: 20");
  World world(def, 9);
  for (int i = 0; i < 20; ++i) {
    const RobotState& r = world.robot(i);
    EXPECT_TRUE(def.zones[0].rect.Contains(r.position_m));
    for (int j = 0; j < i; ++j)
      EXPECT_FALSE(SquaresOverlap(r.position_m, r.angle_rad, world.robot(j).position_m, world.robot(j).angle_rad, 0.3));
  }
  // the seed decides the poses
  World same(def, 9), other(def, 10);
  EXPECT_EQ(same.robot(5).position_m, world.robot(5).position_m);
  EXPECT_NE(other.robot(5).position_m, world.robot(5).position_m);
}

TEST(World, TooManyRobotsForTheZoneIsAnError) { EXPECT_THROW(World(Room("count: 200"), 1), LoadError); }

TEST(World, NoRobotsNeedNoStartZone) {
  // no zone at all, and zones none of which is the start zone
  const World bare(ParseWorld("map: {ascii: \"....\\n....\\n\", resolution_m: 1}\nrobots: {count: 0}\n", "."), 1);
  EXPECT_EQ(bare.robot_count(), 0);
  const World other(ParseWorld("map: {ascii: \"....\\n....\\n\", resolution_m: 1}\n"
                               "zones: [{name: dock, min_m: [0, 0], max_m: [2, 2]}]\nrobots: {count: 0}\n",
                               "."),
                    1);
  EXPECT_EQ(other.robot_count(), 0);
}

TEST(World, TheDocumentedMaximumOfRobotsIsPlaced) {
  // 500 m x 500 m of open floor, all of it the start zone: 100,000 robots of 0.6 m
  const int side = 500;
  std::string text = "map:\n  resolution_m: 1.0\n  ascii: |\n";
  for (int row = 0; row < side; ++row) text += "    " + std::string(side, '.') + "\n";
  text += "zones: [{name: home, min_m: [0, 0], max_m: [500, 500]}]\n";
  text += "robots: {count: 100000, sensors: [position]}\n";
  const World world(ParseWorld(text, "."), 5);
  ASSERT_EQ(world.robot_count(), kMaxRobots);
  // no two overlap: sorted by x, only neighbours within the circumcircle distance can
  std::vector<int> order(kMaxRobots);
  for (int i = 0; i < kMaxRobots; ++i) order[i] = i;
  std::ranges::sort(order, {}, [&](int i) { return world.robot(i).position_m.x(); });
  const double reach_m = 0.6 * std::numbers::sqrt2;
  for (size_t a = 0; a < order.size(); ++a) {
    const RobotState& ra = world.robot(order[a]);
    ASSERT_TRUE(world.def().zones[0].rect.Contains(ra.position_m));
    for (size_t b = a + 1; b < order.size(); ++b) {
      const RobotState& rb = world.robot(order[b]);
      if (rb.position_m.x() - ra.position_m.x() > reach_m) break;
      ASSERT_FALSE(SquaresOverlap(ra.position_m, ra.angle_rad, rb.position_m, rb.angle_rad, 0.3));
    }
  }
}

TEST(World, DemandsMoveTheRobotAndAreClamped) {
  World world(Room("poses: [[10, 5, 0]]"), 1);
  EXPECT_TRUE(world.SetDemand(0, 1.0, 0.0));
  for (int t = 0; t < 10; ++t) world.Step();
  EXPECT_NEAR(world.robot(0).position_m.x(), 11.0, 0.02);
  EXPECT_NEAR(world.reading(0).speed_mps, 1.0, 0.02);
  EXPECT_FALSE(world.SetDemand(0, 1e9, -1e9)) << "clamped";
  EXPECT_DOUBLE_EQ(world.robot(0).demand_speed_mps, world.def().robots.max_speed_mps);
  EXPECT_DOUBLE_EQ(world.robot(0).demand_turn_radps, -world.def().robots.max_turn_rate_radps);
  EXPECT_FALSE(world.SetDemand(0, NAN, 0.0)) << "refused";
  EXPECT_DOUBLE_EQ(world.robot(0).demand_speed_mps, world.def().robots.max_speed_mps) << "the last demand stays";
  world.SetDemand(0, 0.0, 1.0);
  world.Step();
  EXPECT_NEAR(world.reading(0).turn_rate_radps, 1.0, 0.02);
}

TEST(World, BumpingAWallStallsUntilTheRobotTurnsAway) {
  World world(Room("poses: [[17, 5, 0]]"), 1);
  world.SetDemand(0, 1.0, 0.0);
  for (int t = 0; t < 40; ++t) world.Step();
  EXPECT_TRUE(world.robot(0).stalled);
  EXPECT_LT(world.robot(0).position_m.x(), 19.0 - 0.29) << "the wall holds";
  EXPECT_NEAR(world.reading(0).speed_mps, 0.0, 0.05) << "stuck: the encoders read no motion";
  EXPECT_DOUBLE_EQ(world.reading(0).sonar_m[3], kSonarMin_m) << "closer than the sonar minimum";
  // the wall resists the turn (friction) but cannot stop it; then the robot drives away
  const double pressed_x = world.robot(0).position_m.x();
  world.SetDemand(0, 0.0, M_PI);
  for (int t = 0; t < 60 && std::cos(world.robot(0).angle_rad) > -0.95; ++t) world.Step();
  ASSERT_LT(std::cos(world.robot(0).angle_rad), -0.95) << "turned round";
  world.SetDemand(0, 1.0, 0.0);
  for (int t = 0; t < 10; ++t) world.Step();
  EXPECT_FALSE(world.robot(0).stalled);
  EXPECT_LT(world.robot(0).position_m.x(), pressed_x - 0.9);
  EXPECT_GT(world.task().stalled_robot_ticks, 0);
}

TEST(World, RobotsCollideWithEachOther) {
  World world(Room("poses: [[8, 5, 0], [12, 5, 3.14159265]]"), 1);
  world.SetDemand(0, 1.0, 0.0);
  world.SetDemand(1, 1.0, 0.0);
  for (int t = 0; t < 40; ++t) world.Step();
  EXPECT_TRUE(world.robot(0).stalled && world.robot(1).stalled);
  EXPECT_GE((world.robot(0).position_m - world.robot(1).position_m).norm(), 0.58);
}

TEST(World, SonarAndLaserSeeWallsAndRobotsAtTheirRates) {
  World world(Room("poses: [[10, 5, 0], [13, 5, 0]]"), 1);
  const SensorReading& s = world.reading(0);
  EXPECT_NEAR(s.sonar_m[3], 2.7, 1e-6) << "robot 1's back face";
  EXPECT_NEAR(s.sonar_m[6], 4.0, 1e-6) << "left wall at y = 9";
  EXPECT_NEAR(s.sonar_m[0], 4.0, 1e-6) << "right wall at y = 1";
  ASSERT_EQ(s.laser_m.size(), size_t(kLaserBeams));
  EXPECT_NEAR(s.laser_m[180], 2.7, 1e-5);
  EXPECT_NEAR(s.laser_m[0], 4.0, 1e-5) << "-90 degrees";
  EXPECT_NEAR(s.laser_m[360], 4.0, 1e-5) << "+90 degrees";
  EXPECT_NEAR(world.reading(1).sonar_m[3], 5.0, 1e-9) << "the far wall is beyond 5 m";
  EXPECT_NEAR(world.reading(1).laser_m[180], 6.0, 1e-5);
  // laser and regions at 5 Hz, the rest at 10 Hz
  EXPECT_TRUE(s.laser_fresh && s.regions_fresh);
  world.Step();
  EXPECT_FALSE(world.reading(0).laser_fresh || world.reading(0).regions_fresh);
  EXPECT_EQ(world.reading(0).tick, 1);
  world.Step();
  EXPECT_TRUE(world.reading(0).laser_fresh && world.reading(0).regions_fresh);
  EXPECT_DOUBLE_EQ(world.reading(0).time_s, 0.2);
}

TEST(World, RegionsAndLandmarks) {
  World world(Room("poses: [[10, 5, 1.5707963267948966]]"), 1);
  const SensorReading& s = world.reading(0);
  EXPECT_FALSE(s.regions[0]);
  EXPECT_FALSE(s.regions[1]);
  EXPECT_TRUE(s.regions[2]) << "in the middle zone";
  EXPECT_FALSE(s.regions[7]);
  // facing +y: home (centre 3, 5) is to the left (+90 deg), goal (17, 5) to the right
  EXPECT_NEAR(s.home_bearing_rad, M_PI / 2, 1e-9);
  EXPECT_NEAR(s.goal_bearing_rad, -M_PI / 2, 1e-9);
  EXPECT_NEAR(s.heading_rad, M_PI / 2, 1e-6);
}

TEST(World, TransportTask) {
  World world(Room("poses: [[13, 5, 0]]"), 1);
  world.SetDemand(0, 1.0, 0.0);
  while (!world.robot(0).loaded && world.tick() < 100) world.Step();
  ASSERT_TRUE(world.robot(0).loaded);
  ASSERT_TRUE(world.task().first_goal_s.has_value());
  EXPECT_NEAR(*world.task().first_goal_s, 2.0, 0.11);
  EXPECT_EQ(world.task().first_goal_robot, 0);
  // turn round and drive home: one delivery
  world.SetDemand(0, 0.0, M_PI);
  for (int t = 0; t < 10; ++t) world.Step();
  world.SetDemand(0, 1.5, 0.0);
  while (world.robot(0).loaded && world.tick() < 400) world.Step();
  EXPECT_FALSE(world.robot(0).loaded);
  EXPECT_EQ(world.robot(0).deliveries, 1);
  EXPECT_EQ(world.task().deliveries, 1);
  // staying at home delivers nothing more
  for (int t = 0; t < 10; ++t) world.Step();
  EXPECT_EQ(world.task().deliveries, 1);
}

TEST(World, BrokenRobotStops) {
  World world(Room("poses: [[10, 5, 0]]"), 1);
  world.SetDemand(0, 1.0, 0.5);
  world.SetBroken(0);
  world.SetDemand(0, 1.0, 0.5);
  const Vec2 before = world.robot(0).position_m;
  for (int t = 0; t < 10; ++t) world.Step();
  EXPECT_LT((world.robot(0).position_m - before).norm(), 1e-6);
}

TEST(World, PositionNoiseHasTheConfiguredVariance) {
  WorldDef def = Room("poses: [[10, 5, 0]]");
  def.noise.position_variance_m2 = 4.0;
  def.noise.compass_stddev_rad = 0.1;
  World world(def, 3);
  const int n = 20000;
  double sx = 0, sy = 0, sxx = 0, syy = 0, sh2 = 0;
  for (int t = 0; t < n; ++t) {
    world.Step();
    const Vec2 e = world.reading(0).position_m - world.robot(0).position_m;
    sx += e.x();
    sy += e.y();
    sxx += e.x() * e.x();
    syy += e.y() * e.y();
    const double h = WrapAngle(world.reading(0).heading_rad - world.robot(0).angle_rad);
    sh2 += h * h;
  }
  EXPECT_NEAR(sx / n, 0.0, 0.05);
  EXPECT_NEAR(sy / n, 0.0, 0.05);
  EXPECT_NEAR(sxx / n, 4.0, 0.15);
  EXPECT_NEAR(syy / n, 4.0, 0.15);
  EXPECT_NEAR(std::sqrt(sh2 / n), 0.1, 0.005);
}

TEST(World, OdometricDriftGrowsWithDistance) {
  // many robots drive the same distance: the drift's variance is drift^2 * distance per axis
  WorldDef def = Room("count: 12");
  def.noise.drift_m_per_sqrt_m = 0.1;
  def.robots.sensors.Set(SensorId::kSonar, false);
  double sum2 = 0;
  int samples = 0;
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    World world(def, seed);
    for (int t = 0; t < 20; ++t) {
      for (int i = 0; i < world.robot_count(); ++i) world.SetDemand(i, 0.5, 2.0);  // circles in place
      world.Step();
    }
    for (int i = 0; i < world.robot_count(); ++i) {
      const RobotState& r = world.robot(i);
      sum2 += r.drift_m.squaredNorm() / r.odometer_m;
      ++samples;
      EXPECT_LT((world.reading(i).position_m - r.position_m - r.drift_m).norm(), 1e-12);
    }
  }
  EXPECT_NEAR(sum2 / samples, 2 * 0.1 * 0.1, 0.004);
}

TEST(World, SameSeedAndDemandsGiveTheSameStateHash) {
  WorldDef def = Room("count: 15");
  def.noise.position_variance_m2 = 1.0;
  auto run = [&](uint64_t seed) {
    World world(def, seed);
    Wander(world, 300, 0.2);
    return world.StateHash();
  };
  const uint64_t a = run(4);
  EXPECT_EQ(a, run(4));
  EXPECT_NE(a, run(5));
}

// Why world.cpp redefines b2Timer's three functions (ELF interposition) rather than asking Box2D:
// - Box2D 2.4.1 has no option for it: b2_timer.cpp reads gettimeofday whenever __linux__ or
//   __APPLE__ is defined, and b2World::Step, b2Island::Solve and the TOI loop time every phase
//   unconditionally (b2Profile is filled whether or not anyone calls GetProfile).
// - A linker wrapper (-Wl,--wrap) cannot reach them: the calls are inside libbox2d.so, and --wrap
//   rewrites only the references of the objects being linked. An LD_PRELOAD shim is the same
//   interposition, done at run time.
// - Box2D built from Debian's source package (apt-get source box2d, 2.4.1-3) as a static library
//   with __linux__ undefined takes b2_timer.cpp's clock-less branch: its physics time is within
//   the noise of the interposed shared library's (median 1.14x over 6 rounds at 1,000 robots,
//   against 3.0x for Box2D with its clock; bench/results/polyglot-box2d-clock.csv). It would
//   need Box2D's sources in this tree (the build cannot download them), and it changes b2Timer's
//   layout between Box2D and the headers Arena includes: another one-definition-rule break, in
//   a vendored copy of the library to keep up to date. Interposition stays.
// This test fails if the interposition stops working (a Box2D linked with -Bsymbolic, or one
// that inlines its timer): then only the speed of a step would change.
TEST(World, BoxProfileClockIsNotRead) {
  // world.cpp replaces Box2D's profiling timer, which Box2D's own step calls through its PLT:
  // a step that spends 5 ms in a contact callback must still report no time
  struct Slow : b2ContactListener {
    void BeginContact(b2Contact*) override { std::this_thread::sleep_for(std::chrono::milliseconds(5)); }
  } slow;
  World world(Room("poses: [[10, 5, 0]]"), 1);  // links world.cpp, as every user of arena::core does
  world.Step();
  b2World physics(b2Vec2(0.0f, 0.0f));
  physics.SetContactListener(&slow);
  b2PolygonShape box;
  box.SetAsBox(0.5f, 0.5f);
  for (float x : {0.0f, 0.5f}) {
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position.Set(x, 0.0f);
    physics.CreateBody(&bd)->CreateFixture(&box, 1.0f);
  }
  const auto started = std::chrono::steady_clock::now();
  physics.Step(0.1f, 8, 3);
  ASSERT_GE(std::chrono::steady_clock::now() - started, std::chrono::milliseconds(5)) << "the contact began";
  EXPECT_EQ(physics.GetProfile().step, 0.0f);
  EXPECT_EQ(physics.GetProfile().collide, 0.0f);
}

// position and compass noise (draws that a reading out of turn would shift) and the laser
void WithNoiseAndLaser(WorldDef& def) {
  def.noise.position_variance_m2 = 0.5;
  def.noise.compass_stddev_rad = 0.1;
  def.robots.sensors.Set(SensorId::kLaser, true);
}

// sensing on several threads reads exactly what one thread reads: same hash, same readings
TEST(World, SensingThreadsGiveTheSameReadingsAsOne) {
  // the hall with pillars, robots starting all over it
  WorldDef def = testing::Hall(R"(  - {name: goal, min_m: [50, 1], max_m: [59, 29]}
robots:
  count: 150
)");
  WithNoiseAndLaser(def);
  auto run = [&](int threads) {
    def.physics.threads = threads;
    World world(def, 3);
    EXPECT_EQ(world.threads(), threads);
    Wander(world, 40, 0.3);
    std::vector<SensorReading> readings;
    for (int i = 0; i < world.robot_count(); ++i) readings.push_back(world.reading(i));
    return std::pair{world.StateHash(), readings};
  };
  const auto [hash1, readings1] = run(1);
  for (int threads : {2, 3}) {
    const auto [hash, readings] = run(threads);
    EXPECT_EQ(hash, hash1) << threads << " threads";
    for (size_t i = 0; i < readings.size(); ++i) {
      EXPECT_EQ(readings[i].sonar_m, readings1[i].sonar_m) << i;
      EXPECT_EQ(readings[i].laser_m, readings1[i].laser_m) << i;
      EXPECT_EQ(readings[i].heading_rad, readings1[i].heading_rad) << i;
      EXPECT_EQ(readings[i].position_m, readings1[i].position_m) << i;
    }
  }
}

// The benchmark's worlds: robots at the density of the base map, or fewer on the map of more
TEST(World, AScaledWorldCanHoldFewerRobotsThanItsMapIsFor) {
  const OccupancyGrid base = testing::Hall("robots:\n  count: 1\n").grid;
  const WorldDef big = ScaledWorld(base, 2400, 20, 5), few = ScaledWorld(base, 100, 20, 5, 2400);
  EXPECT_EQ(few.grid.width, big.grid.width);
  EXPECT_EQ(few.grid.height, big.grid.height);
  EXPECT_EQ(few.grid.cells, big.grid.cells);
  ASSERT_EQ(few.robots.poses.size(), 100u);
  EXPECT_EQ(few.robots.count, 100);
  EXPECT_GT(big.grid.width, 4 * ScaledWorld(base, 100, 20, 5).grid.width) << "the map grows with the robots";
  EXPECT_EQ(ScaledWorld(base, 100, 20, 5, 100).robots.poses, ScaledWorld(base, 100, 20, 5).robots.poses);
  const double reach = 0.5 * few.robots.footprint_m * std::numbers::sqrt2;
  for (size_t i = 0; i < few.robots.poses.size(); ++i) {
    const Eigen::Vector3d& p = few.robots.poses[i];
    EXPECT_FALSE(few.grid.Occupied(int(p.x() / few.grid.resolution_m), int(p.y() / few.grid.resolution_m))) << i;
    for (size_t j = 0; j < i; ++j) EXPECT_GT((p - few.robots.poses[j]).head<2>().norm(), 2 * reach) << i << " " << j;
  }
}

// From 1,024 robots per thread, the free robots are decided on the sensing threads too
TEST(World, FreeRobotsAreTheSameOnOneThreadAndTwo) {
  // the hall tiled for 2,400 robots, 20 in each copy
  const WorldDef def_one = ScaledWorld(testing::Hall("robots:\n  count: 1\n").grid, 2400, 20, 5);
  auto run = [&](int threads) {
    WorldDef def = def_one;
    def.physics.threads = threads;
    World world(def, 3);
    EXPECT_EQ(world.threads(), threads);
    std::vector<uint8_t> free;
    for (int t = 0; t < 10; ++t) {
      Wander(world, 1, 0.3);
      free.insert(free.end(), world.free_robots().begin(), world.free_robots().end());
    }
    return std::pair{world.StateHash(), free};
  };
  const auto [hash1, free1] = run(1);
  const auto [hash2, free2] = run(2);
  EXPECT_EQ(hash2, hash1);
  EXPECT_EQ(free2, free1);
  const auto count = std::count(free1.begin(), free1.end(), 1);
  EXPECT_GT(count, 0);
  EXPECT_LT(count, std::ssize(free1)) << "some robots are near walls or each other";
}

// From 512 robots on, with 2 threads, the robots that no solved robot can be seen from are
// sensed while Box2D steps, and one that a solved robot came into sight of reads again
TEST(World, SensingBesideBox2DReadsWhatSensingAfterItReads) {
  WorldDef def = ScaledWorld(testing::Hall("robots:\n  count: 1\n").grid, 2400, 20, 5);
  WithNoiseAndLaser(def);
  auto run = [&](int threads) {
    def.physics.threads = threads;
    World world(def, 3);
    std::vector<std::vector<SensorReading>> ticks;
    BesideBox2D beside;
    for (int t = 0; t < 40; ++t) {
      Wander(world, 1, 0.3);
      beside.sensed += world.beside_box2d().sensed;
      beside.sensed_again += world.beside_box2d().sensed_again;
      ticks.emplace_back();
      for (int i = 0; i < world.robot_count(); ++i) ticks.back().push_back(world.reading(i));
    }
    return std::tuple{world.StateHash(), ticks, beside};
  };
  const auto [hash1, ticks1, beside1] = run(1);
  const auto [hash2, ticks2, beside2] = run(2);
  EXPECT_EQ(beside1.sensed, 0u) << "one thread senses after Box2D";
  EXPECT_GT(beside2.sensed, 40u * 2400 / 2) << "most robots are sensed beside Box2D";
  EXPECT_GT(beside2.sensed_again, 0u) << "the world is crowded enough for a solved robot to come into sight";
  EXPECT_EQ(hash2, hash1);
  for (size_t t = 0; t < ticks1.size(); ++t)
    for (size_t i = 0; i < ticks1[t].size(); ++i) {
      const SensorReading &a = ticks1[t][i], &b = ticks2[t][i];
      ASSERT_EQ(b.sonar_m, a.sonar_m) << "tick " << t << " robot " << i;
      ASSERT_EQ(b.laser_m, a.laser_m) << "tick " << t << " robot " << i;
      ASSERT_EQ(b.position_m, a.position_m) << "tick " << t << " robot " << i;
      ASSERT_EQ(b.heading_rad, a.heading_rad) << "tick " << t << " robot " << i;
      ASSERT_EQ(b.speed_mps, a.speed_mps) << "tick " << t << " robot " << i;
    }
}

// A robot sensed beside Box2D that a solved robot drives into sight of within the tick reads
// again: robot A, solved beside a wall, drives at B at top speed, from just beyond what B could
// see before the step (and what the 1 m cells of the mask round up to) to within its front sonar
TEST(World, ARobotThatASolvedRobotDrivesIntoSightOfReadsAgain) {
  WorldDef def = testing::Hall("robots:\n  count: 1\n");
  OccupancyGrid& g = def.grid;
  g = OccupancyGrid{.width = 300, .height = 300, .resolution_m = 1.0, .origin_m = Vec2::Zero(), .cells = {}};
  g.cells.assign(size_t(g.width) * g.height, 0);
  for (int x = 276; x <= 282; ++x) g.cells[151 * g.width + x] = 1;  // the wall along A's path
  def.robots.poses.clear();
  for (int a = 0; a < 46; ++a)
    for (int b = 0; b < 46; ++b) def.robots.poses.emplace_back(3 + 6 * a, 3 + 6 * b, 0);  // free, apart
  const double seen_m = kSonarMax_m + 0.5 * def.robots.footprint_m * std::numbers::sqrt2 + 0.01;
  const double xa = 286 - 0.01 - seen_m, xb = 286.001, y = 150.6;
  def.robots.poses.emplace_back(xa, y, 0.0);               // A: 0.4 m below the wall, so solved
  def.robots.poses.emplace_back(xb, y, std::numbers::pi);  // B: facing A
  def.robots.count = int(def.robots.poses.size());
  const int a = def.robots.count - 2, b = def.robots.count - 1;
  auto run = [&](int threads) {
    def.physics.threads = threads;
    World world(def, 3);
    world.SetDemand(a, def.robots.max_speed_mps, 0.0);
    world.Step();
    EXPECT_FALSE(world.free_robots()[a]);
    EXPECT_TRUE(world.free_robots()[b]);
    return std::pair{world.reading(b).sonar_m, world.beside_box2d()};
  };
  const auto [sonar1, beside1] = run(1);
  const auto [sonar2, beside2] = run(2);
  EXPECT_GE(beside2.sensed, size_t(def.robots.count - 2));
  EXPECT_GE(beside2.sensed_again, 1u);
  const int front = kSonarBeams / 2;
  EXPECT_LT(sonar1[front], kSonarMax_m - 0.01) << "B sees A after the step";
  EXPECT_EQ(sonar2, sonar1);
}

TEST(World, AutomaticThreadsLeaveSmallWorldsOnOneThread) {
  PhysicsDef auto_threads;
  EXPECT_EQ(EffectiveThreads(auto_threads, 20), 1);
  EXPECT_GE(EffectiveThreads(auto_threads, 10000), 1);
  EXPECT_LE(EffectiveThreads(auto_threads, 10000), PhysicsDef::kMaxThreads);
  auto_threads.threads = 4;
  EXPECT_EQ(EffectiveThreads(auto_threads, 20), 4);
  EXPECT_EQ(EffectiveThreads(auto_threads, 2), 2);
}

}  // namespace
}  // namespace arena
