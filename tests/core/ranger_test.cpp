#include "arena/core/ranger.h"

#include <box2d/box2d.h>
#include <gtest/gtest.h>
#include <malloc.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "arena/core/rng.h"
#include "arena/core/world_def.h"

namespace arena {
namespace {

// Box2D's own ray cast over the same merged rectangles is the oracle
class Oracle : public b2RayCastCallback {
 public:
  explicit Oracle(const OccupancyGrid& g) : world_(b2Vec2(0, 0)) {
    b2BodyDef bd;
    ground_ = world_.CreateBody(&bd);
    auto box = [&](const Vec2& lo, const Vec2& hi) {
      b2PolygonShape shape;
      shape.SetAsBox(float(0.5 * (hi.x() - lo.x())), float(0.5 * (hi.y() - lo.y())),
                     b2Vec2(float(0.5 * (lo.x() + hi.x())), float(0.5 * (lo.y() + hi.y()))), 0);
      ground_->CreateFixture(&shape, 0);
    };
    for (const CellRect& r : MergeOccupiedCells(g))
      box(g.origin_m + g.resolution_m * Vec2(r.x0, r.y0), g.origin_m + g.resolution_m * Vec2(r.x1, r.y1));
    // the outside of the grid is occupied: a frame of boxes round it
    const Rect b = g.Bounds();
    box(b.min_m - Vec2(1, 1), {b.max_m.x() + 1, b.min_m.y()});
    box({b.min_m.x() - 1, b.max_m.y()}, b.max_m + Vec2(1, 1));
    box({b.min_m.x() - 1, b.min_m.y()}, {b.min_m.x(), b.max_m.y()});
    box({b.max_m.x(), b.min_m.y()}, {b.max_m.x() + 1, b.max_m.y()});
  }
  void AddRobot(const Vec2& c, double angle, double half) {
    b2BodyDef bd;
    bd.position.Set(float(c.x()), float(c.y()));
    bd.angle = float(angle);
    b2PolygonShape box;
    box.SetAsBox(float(half), float(half));
    world_.CreateBody(&bd)->CreateFixture(&box, 0);
  }
  double Cast(const Vec2& o, const Vec2& d, double max_m) {
    best_ = 1.0;
    world_.RayCast(this, b2Vec2(float(o.x()), float(o.y())),
                   b2Vec2(float(o.x() + max_m * d.x()), float(o.y() + max_m * d.y())));
    return best_ * max_m;
  }
  float ReportFixture(b2Fixture*, const b2Vec2&, const b2Vec2&, float fraction) override {
    best_ = std::min(best_, double(fraction));
    return fraction;
  }

 private:
  b2World world_;
  b2Body* ground_;
  double best_ = 1.0;
};

constexpr const char* kBoulders =
    "########################################\n"
    "#......................................#\n"
    "#....####.............................##\n"
    "#....####...........#####.............##\n"
    "#....####..........#######............##\n"
    "#...................#####..............#\n"
    "#......................................#\n"
    "#.........##...........................#\n"
    "#.........##..............#............#\n"
    "#..........................#...........#\n"
    "#...........................#..........#\n"
    "#............................#.........#\n"
    "#......####....................#.......#\n"
    "#......####............................#\n"
    "#......................................#\n"
    "########################################\n";

// an open square grid of `side` cells with `count` occupied cells scattered at random
OccupancyGrid ScatteredCells(int side, double resolution_m, int count, Rng& rng) {
  OccupancyGrid g;
  g.width = g.height = side;
  g.resolution_m = resolution_m;
  g.cells.assign(size_t(side) * side, 0);
  for (int k = 0; k < count; ++k) g.cells[size_t(rng.Uniform(0, side)) * side + size_t(rng.Uniform(0, side))] = 1;
  return g;
}

// the largest AnonHugePages of this process's mappings, KiB (/proc/self/smaps)
long LargestHugeMappingKiB() {
  std::ifstream smaps("/proc/self/smaps");
  long largest = 0;
  for (std::string line; std::getline(smaps, line);)
    if (line.starts_with("AnonHugePages:")) largest = std::max(largest, std::stol(line.substr(14)));
  return largest;
}

TEST(Ranger, ALargeFieldIsOnHugePagesAfterTheHeapWasUsed) {
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(thp, modes);
  if (modes.find("[never]") != std::string::npos || modes.empty()) GTEST_SKIP() << "no transparent huge pages here";
  // a map's build touches heap memory and frees it, and memory handed out again from there
  // stays on 4 KiB pages whatever the advice: 48 MiB of heap, touched and freed
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  void* scratch = std::malloc(size_t(48) << 20);
  ASSERT_NE(scratch, nullptr);
  std::memset(scratch, 1, size_t(48) << 20);
  std::free(scratch);
  OccupancyGrid g;  // 4,096 cells square: a field of 8 MiB at 4 bits a cell
  g.width = g.height = 4096;
  g.resolution_m = 0.05;
  g.cells.assign(size_t(g.width) * g.height, 0);
  for (int y = 0; y < g.height; y += 64)
    for (int x = 0; x < g.width; ++x) g.cells[size_t(y) * g.width + x] = 1;
  const long before = LargestHugeMappingKiB();
  Ranger ranger(g, 0.3);
  const long after = LargestHugeMappingKiB();
  EXPECT_GE(after, 8 << 10) << "huge pages before the ranger: " << before << " KiB in the largest mapping";
  EXPECT_NEAR(ranger.CastGrid({10.0, 1.0}, Heading(M_PI / 2), 8.0), 2.2, 1e-9);  // the wall of row 64
}

TEST(Ranger, WallAtKnownDistance) {
  // a wall occupying x in [5.0, 5.1): a beam from x = 2 reads 3 m straight on, 3/cos(a) at a
  OccupancyGrid g;
  g.width = 100;
  g.height = 100;
  g.resolution_m = 0.1;
  g.cells.assign(100 * 100, 0);
  for (int y = 0; y < 100; ++y) g.cells[y * 100 + 50] = 1;
  Ranger ranger(g, 0.3);
  const Vec2 o(2.0, 5.05);
  EXPECT_NEAR(ranger.CastGrid(o, Heading(0.0), 8.0), 3.0, 1e-9);
  for (double deg : {15.0, 30.0, -30.0, 45.0}) {
    const double a = deg * M_PI / 180;
    EXPECT_NEAR(ranger.CastGrid(o, Heading(a), 8.0), 3.0 / std::cos(a), 1e-9) << deg;
  }
  EXPECT_DOUBLE_EQ(ranger.CastGrid(o, Heading(M_PI), 1.5), 1.5) << "nothing within range reads the maximum";
  EXPECT_NEAR(ranger.CastGrid(o, Heading(M_PI), 8.0), 2.0, 1e-9) << "the outside of the grid is a wall";
  EXPECT_DOUBLE_EQ(ranger.CastGrid({5.05, 5.0}, Heading(0.0), 8.0), 0.0) << "inside a wall reads 0";
}

// what free robots are decided by: the clearance (never more than the true distance to a wall or
// the grid's edge), the exact wall test and the robots near a point
TEST(Ranger, WallClearanceWallsAndTargetsWithin) {
  Rng rng(4, 0);
  const OccupancyGrid g = ScatteredCells(200, 0.1, 150, rng);
  const Ranger ranger(g, 0.3);
  for (int k = 0; k < 2000; ++k) {
    const Vec2 p(rng.Uniform(0, 20), rng.Uniform(0, 20));
    double nearest = std::min({p.x(), p.y(), 20 - p.x(), 20 - p.y()});
    for (int y = 0; y < 200; ++y)
      for (int x = 0; x < 200; ++x)
        if (g.Occupied(x, y)) {
          const Vec2 lo(0.1 * x, 0.1 * y), hi = lo + Vec2(0.1, 0.1);
          nearest = std::min(nearest, (p.cwiseMax(lo).cwiseMin(hi) - p).norm());
        }
    ASSERT_LE(ranger.WallClearance(p), nearest + 1e-12) << p.transpose();
    // the field holds 4 bits a cell: up to 14 cells exact to within two cells' diagonals, beyond
    // that at least 14 cells
    ASSERT_GE(ranger.WallClearance(p), std::min(nearest - 2 * 0.1 * std::sqrt(2.0), 1.4))
        << "within two cells' diagonals";
    // the exact test, at distances on both sides of the nearest wall (not at ties)
    for (const double d : {0.05, 0.2, 0.35, 0.5, 1.0, 2.5}) {
      if (std::abs(d - nearest) < 1e-6) continue;
      ASSERT_EQ(ranger.WallWithin(p, d), nearest <= d) << p.transpose() << " within " << d << ", nearest " << nearest;
    }
  }
  Ranger robots(g, 0.3);
  robots.SetTargets(std::vector<RangeTarget>{{{5, 5}, 1, 0}, {{6, 5}, 1, 0}, {{15, 15}, 1, 0}});
  EXPECT_TRUE(robots.TargetWithin({5, 5}, 1.01, 0));
  EXPECT_FALSE(robots.TargetWithin({5, 5}, 0.99, 0));
  EXPECT_FALSE(robots.TargetWithin({15, 15}, 5.0, 2)) << "not itself";
}

// robots are visited bucket by bucket, the buckets in Z-order, both ways: a counting sort where
// most buckets hold robots, a sort of the occupied buckets where a few robots are on a large map
TEST(Ranger, TargetsInBucketOrderFollowZOrder) {
  auto check = [](int cells, std::vector<RangeTarget> targets) {
    OccupancyGrid g;
    g.width = g.height = cells;
    g.resolution_m = 0.1;
    g.cells.assign(size_t(cells) * cells, 0);
    Ranger ranger(g, 0.3);
    ranger.SetTargets(targets);
    const std::span<const int> order = ranger.TargetsInBucketOrder();
    ASSERT_EQ(order.size(), targets.size());
    auto key = [&](int i) {
      return MortonKey(uint32_t(targets[i].center_m.x() / 5.5), uint32_t(targets[i].center_m.y() / 5.5));
    };
    // bucket by bucket in Z-order, within a bucket in index order
    for (size_t k = 1; k < order.size(); ++k)
      EXPECT_LT(std::pair(key(order[k - 1]), order[k - 1]), std::pair(key(order[k]), order[k])) << k;
  };
  std::vector<RangeTarget> every_bucket;  // 22 m: 4 x 4 buckets of 5.5 m, one robot each
  for (int by = 3; by >= 0; --by)
    for (int bx = 3; bx >= 0; --bx) every_bucket.push_back({{5.5 * bx + 2.75, 5.5 * by + 2.75}, 1, 0});
  check(220, every_bucket);
  std::vector<RangeTarget> few;  // 19 robots about 13 points, in a few of the 1,600 buckets of 220 m
  Rng rng(3);
  for (int i = 0; i < 13; ++i) {
    const Vec2 c(rng.Uniform(1.0, 219.0), rng.Uniform(1.0, 219.0));
    few.push_back({c, 1, 0});
    if (i % 2) few.push_back({c + Vec2(0.5, 0.3), 1, 0});
  }
  check(2200, few);
}

TEST(Ranger, GridCastAgreesWithBox2D) {
  const OccupancyGrid g = GridFromAscii(kBoulders, 0.25, Vec2(-3.0, 1.0));
  Ranger ranger(g, 0.3);
  Oracle oracle(g);
  Rng rng(11);
  int checked = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec2 o(rng.Uniform(-3.0, 7.0), rng.Uniform(1.0, 5.0));
    if (g.OccupiedAt(o)) continue;
    const Vec2 d = Heading(rng.Uniform(-M_PI, M_PI));
    const double max_m = rng.Uniform(0.5, 12.0);
    ASSERT_NEAR(ranger.CastGrid(o, d, max_m), oracle.Cast(o, d, max_m), 1e-3)
        << "ray from " << o.transpose() << " dir " << d.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 2000);
}

TEST(Ranger, LargeOpenMapsSkipButNeverPassWalls) {
  // a big open grid with scattered single cells: the clearance jumps must not skip any
  Rng rng(3);
  const OccupancyGrid g = ScatteredCells(400, 0.05, 300, rng);
  Ranger ranger(g, 0.3);
  Oracle oracle(g);
  for (int i = 0; i < 3000; ++i) {
    const Vec2 o(rng.Uniform(0.0, 20.0), rng.Uniform(0.0, 20.0));
    if (g.OccupiedAt(o)) continue;
    const Vec2 d = Heading(rng.Uniform(-M_PI, M_PI));
    ASSERT_NEAR(ranger.CastGrid(o, d, 8.0), oracle.Cast(o, d, 8.0), 1e-3) << o.transpose();
  }
}

TEST(Ranger, RobotsAreSeenExactly) {
  OccupancyGrid g;
  g.width = g.height = 200;
  g.resolution_m = 0.1;
  g.cells.assign(200 * 200, 0);
  Ranger ranger(g, 0.3);
  Oracle oracle(g);
  Rng rng(5);
  std::vector<RangeTarget> targets;
  for (int i = 0; i < 40; ++i) {
    const Vec2 c(rng.Uniform(2, 18), rng.Uniform(2, 18));
    const double a = rng.Uniform(-M_PI, M_PI);
    targets.push_back({c, std::cos(a), std::sin(a)});
    oracle.AddRobot(c, a, 0.3);
  }
  ranger.SetTargets(targets);
  for (int i = 0; i < 2000; ++i) {
    const Vec2 o(rng.Uniform(1, 19), rng.Uniform(1, 19));
    bool inside = false;
    for (const auto& t : targets) inside |= (t.center_m - o).norm() < 0.45;
    if (inside) continue;
    const Vec2 d = Heading(rng.Uniform(-M_PI, M_PI));
    double ours = ranger.CastGrid(o, d, 5.0);
    ranger.CastTargets(o, {&d, 1}, -1, {&ours, 1});
    ASSERT_NEAR(ours, oracle.Cast(o, d, 5.0), 1e-3) << o.transpose();
  }
  // a robot straight ahead at 2 m: its near face at 1.7 m; the sensing robot ignores itself;
  // a beam keeps a range shorter than the robot's, and several beams are cast at once
  ranger.SetTargets(std::vector<RangeTarget>{{Vec2(5, 5), 1, 0}, {Vec2(7, 5), 1, 0}});
  std::vector<int> nearby;
  ranger.Nearby(Vec2(5, 5), 5.0, 0, nearby);
  ASSERT_EQ(nearby, std::vector<int>{1});
  const Vec2 dirs[] = {Heading(0), Heading(0), Heading(M_PI / 2), Heading(0.1)};
  double range[] = {5.0, 1.0, 5.0, 5.0};
  ranger.CastTargets(Vec2(5, 5), dirs, 0, range);
  EXPECT_NEAR(range[0], 1.7, 1e-12);
  EXPECT_EQ(range[1], 1.0);
  EXPECT_EQ(range[2], 5.0);
  EXPECT_NEAR(range[3], 1.7 / std::cos(0.1), 1e-12);
}

TEST(Ranger, FanSweepEqualsBeamByBeamCasting) {
  // the laser's fan sweep must give what tracing each beam gives, walls and grid edge alike;
  // the hard map's walls are several cells thick, so that the sweep's skipping of cells that
  // face away from the origin is exercised
  const OccupancyGrid boulders = GridFromAscii(kBoulders, 0.25, Vec2(-3.0, 1.0));
  Rng rng(21);
  const OccupancyGrid open = ScatteredCells(300, 0.1, 400, rng);
  const OccupancyGrid hard = LoadWorldFile(std::string(ARENA_SOURCE_DIR) + "/maps/hard.yaml").grid;
  for (const OccupancyGrid* g : std::vector<const OccupancyGrid*>{&boulders, &open, &hard}) {
    Ranger ranger(*g, 0.3);
    const Rect b = g->Bounds();
    for (int i = 0; i < 300; ++i) {
      const Vec2 o(rng.Uniform(b.min_m.x(), b.max_m.x()), rng.Uniform(b.min_m.y(), b.max_m.y()));
      const double heading = rng.Uniform(-M_PI, M_PI);
      std::vector<float> fan(361);
      ranger.CastFan(o, heading, -M_PI / 2, M_PI / 360, 361, 8.0, fan.data());
      for (int k = 0; k < 361; ++k) {
        const double beam = ranger.CastGrid(o, Heading(heading - M_PI / 2 + k * M_PI / 360), 8.0);
        ASSERT_NEAR(fan[k], beam, 1e-5) << "beam " << k << " from " << o.transpose() << " heading " << heading;
      }
    }
  }
}

TEST(Ranger, FanSweepSeesRobotsAndAnyFanLikeSingleBeams) {
  // robots in the fan, and fans other than the laser's (narrow, full circle, wrapping past
  // +-pi): the culling of whole buckets and robots by angle must not lose a beam
  Rng rng(33);
  const OccupancyGrid g = ScatteredCells(300, 0.1, 250, rng);
  Ranger ranger(g, 0.3);
  std::vector<RangeTarget> robots;
  for (int i = 0; i < 60; ++i) {
    const double a = rng.Uniform(-M_PI, M_PI);
    robots.push_back({Vec2(rng.Uniform(1.0, 29.0), rng.Uniform(1.0, 29.0)), std::cos(a), std::sin(a)});
  }
  ranger.SetTargets(robots);
  struct Fan {
    double first, step;
    int count;
  };
  const Fan fans[] = {{-M_PI / 2, M_PI / 360, 361}, {-0.2, 0.01, 41}, {-M_PI, 2 * M_PI / 360, 360}, {2.5, 0.02, 100}};
  std::vector<int> nearby;
  int robot_hits = 0;
  for (int i = 0; i < 400; ++i) {
    const int self = i % int(robots.size());
    const Vec2 o = robots[self].center_m;
    const double heading = rng.Uniform(-M_PI, M_PI);
    const Fan& f = fans[i % 4];
    ranger.Nearby(o, 8.0, self, nearby);
    std::vector<float> fan(size_t(f.count));
    ranger.CastFan(o, heading, f.first, f.step, f.count, 8.0, fan.data(), nearby);
    for (int k = 0; k < f.count; ++k) {
      const Vec2 dir = Heading(heading + f.first + k * f.step);
      const double wall = ranger.CastGrid(o, dir, 8.0);
      double robot = 8.0;
      ranger.CastTargets(o, {&dir, 1}, self, {&robot, 1});
      robot_hits += robot < wall;
      ASSERT_NEAR(fan[k], std::min(wall, robot), 1e-5)
          << "beam " << k << " of fan " << i % 4 << " from " << o.transpose();
    }
  }
  EXPECT_GT(robot_hits, 500) << "the fans must see robots for this test to mean anything";
}

}  // namespace
}  // namespace arena
