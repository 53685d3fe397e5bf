// Box2D only where contacts are: free robots move outside Box2D's solve by Box2D's own
// arithmetic. Box2D itself is the oracle: the same world with physics.free_kinematics off.
#include "free_motion.h"

#include <box2d/box2d.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <functional>
#include <numbers>

#include "arena/core/error.h"
#include "arena/core/rng.h"
#include "arena/core/world.h"
#include "room_world.h"

namespace arena {
namespace {

using testing::Room;

bool SameBits(float a, float b) { return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b); }

// a solved body and an unsolved twin, driven by the same random demands (signed zeros, turns past
// Box2D's per-step cap and speeds past its per-step translation cap included)
TEST(FreeMotion, StepAloneIsBox2DsStepBitForBit) {
  for (const float dt : {0.1f, 0.05f, 0.02f}) {
    b2World physics(b2Vec2(0, 0));
    b2PolygonShape square;
    square.SetAsBox(0.3f, 0.3f);
    auto make = [&](float x) {
      b2BodyDef bd;
      bd.type = b2_dynamicBody;
      bd.allowSleep = false;
      bd.position.Set(x, 3.0f);
      bd.angle = 2.5f;
      b2Body* b = physics.CreateBody(&bd);
      b->CreateFixture(&square, 1.0f);
      return b;
    };
    b2Body* solved = make(5.0f);
    b2Body* twin = make(1000.0f);
    twin->SetEnabled(false);
    twin->SetTransform(solved->GetPosition(), solved->GetAngle());
    FreeBody alone = Detach(*twin);
    Rng rng(7, 0);
    for (int step = 0; step < 3000; ++step) {
      const int kind = step % 7;
      const float v = kind == 0 ? 0.0f : kind == 1 ? -0.0f : kind == 2 ? 40.0f : float(rng.Uniform(-4, 4));
      const float w = kind == 3 ? 0.0f : kind == 4 ? 60.0f : float(rng.Uniform(-5.3, 5.3));
      const b2Rot& q = solved->GetTransform().q;
      solved->SetLinearVelocity(b2Vec2(v * q.c, v * q.s));
      solved->SetAngularVelocity(w);
      physics.Step(dt, 4, 2);
      StepAlone(alone, v, w, dt);
      // the free motion, and every 50 steps the body it is put back into
      auto same = [&](const FreeBody& moved) {
        return SameBits(moved.xf.p.x, solved->GetPosition().x) && SameBits(moved.xf.p.y, solved->GetPosition().y) &&
               SameBits(moved.center.x, solved->GetWorldCenter().x) &&
               SameBits(moved.center.y, solved->GetWorldCenter().y) && SameBits(moved.angle, solved->GetAngle()) &&
               SameBits(moved.xf.q.c, solved->GetTransform().q.c) &&
               SameBits(moved.xf.q.s, solved->GetTransform().q.s) &&
               SameBits(moved.velocity.x, solved->GetLinearVelocity().x) &&
               SameBits(moved.velocity.y, solved->GetLinearVelocity().y) &&
               SameBits(moved.turn, solved->GetAngularVelocity());
      };
      ASSERT_TRUE(same(alone)) << step;
      if (step % 50 == 0) {
        Reattach(alone, *twin);
        ASSERT_TRUE(same(Detach(*twin))) << step;
      }
      ASSERT_GT(std::abs(solved->GetPosition().x), 0.0f);  // (a pose at exactly 0 would hide a signed zero)
    }
  }
}

WorldDef Hall(int robots, double max_speed_mps) {
  return testing::Hall("robots:\n  count: " + std::to_string(robots) +
                       "\n  max_speed_mps: " + std::to_string(max_speed_mps) + "\n  sensors: [position, sonar]\n");
}

// top speed, weaving, turning on the spot (and creeping) when the front sonar sees something
// within `shy_m`
std::function<void(World&, int)> Weave(double shy_m) {
  return [shy_m](World& world, int t) {
    const double vmax = world.def().robots.max_speed_mps;
    for (int i = 0; i < world.robot_count(); ++i) {
      const bool blocked = world.reading(i).sonar_m[3] < shy_m;
      world.SetDemand(i, blocked ? 0.2 * vmax : vmax, blocked ? 2.0 : 0.6 * std::sin(0.05 * t + i));
    }
  };
}

// The same scene with and without free robots, tick by tick.
struct Paired {
  int first_difference = -1;  // the first tick whose state hash or stall flags differ
  int first_touch = -1;       // the first tick after which a robot is stalled
  int free_robot_ticks = 0, stalled_robot_ticks = 0;
  double max_position_error_m = 0, max_angle_error_rad = 0;
};
Paired RunPaired(WorldDef def, int ticks, const std::function<void(World&, int)>& drive) {
  def.physics.free_kinematics = false;
  World box(def, 3);
  def.physics.free_kinematics = true;
  World hybrid(def, 3);
  Paired out;
  for (int t = 0; t < ticks; ++t) {
    drive(box, t);
    drive(hybrid, t);
    box.Step();
    hybrid.Step();
    bool differ = box.StateHash() != hybrid.StateHash();
    for (int i = 0; i < hybrid.robot_count(); ++i) {
      const RobotState &a = box.robot(i), &b = hybrid.robot(i);
      out.free_robot_ticks += hybrid.free_robots()[i];
      out.stalled_robot_ticks += a.stalled;
      if (a.stalled && out.first_touch < 0) out.first_touch = t;
      differ = differ || a.stalled != b.stalled;
      out.max_position_error_m = std::max(out.max_position_error_m, (a.position_m - b.position_m).norm());
      out.max_angle_error_rad = std::max(out.max_angle_error_rad, std::abs(WrapAngle(a.angle_rad - b.angle_rad)));
    }
    if (differ && out.first_difference < 0) out.first_difference = t;
  }
  return out;
}

TEST(FreeMotion, TheWorldFileTurnsItOff) {
  EXPECT_TRUE(Room("count: 1").physics.free_kinematics) << "on by default";
  EXPECT_FALSE(Room("count: 1", "physics: {free_kinematics: false}").physics.free_kinematics);
  EXPECT_THROW(Room("count: 1", "physics: {free_kinematics: 3}"), LoadError);
}

// a robot driven at a wall at top speed, pressing, turning away and leaving: free, solved, free
TEST(FreeMotion, AWallIsMetAsBox2DMeetsItBitForBit) {
  const Paired run = RunPaired(Room("poses: [[14, 5, 0.2]]"), 120, [](World& w, int t) {
    w.SetDemand(0, t < 60 || t >= 80 ? 1.6 : 0.0, t < 60 || t >= 80 ? 0.0 : 2.0);
  });
  EXPECT_EQ(run.first_difference, -1);
  EXPECT_GT(run.free_robot_ticks, 40) << "free on the way in and out";
  EXPECT_GT(run.stalled_robot_ticks, 20) << "and pressed against the wall between";
}

// a robot brushing the corner of a pillar: 2 cm of its side meets the corner at top speed
TEST(FreeMotion, ACornerIsBrushedAsBox2DBrushesItBitForBit) {
  WorldDef def = Room("poses: [[6, 4.72, 0]]");
  def.grid.cells[5 * def.grid.width + 10] = 1;  // the pillar: cell (10, 5), from y = 5 m up
  const Paired run = RunPaired(def, 80, [](World& w, int) { w.SetDemand(0, 1.6, 0.0); });
  EXPECT_EQ(run.first_difference, -1);
  EXPECT_GT(run.free_robot_ticks, 20);
  EXPECT_GT(run.stalled_robot_ticks, 0) << "the corner was touched";
}

// Two robots meeting head-on at top speed, a little off centre, pushing, then backing away. A
// robot that rejoins Box2D's solve gets a new broad-phase proxy, which can swap the two bodies of
// their contact: the same physics with other rounding, so this one is within a tolerance.
TEST(FreeMotion, RobotsMeetingHeadOnCollideAsInBox2DWithinATolerance) {
  const Paired run = RunPaired(Room("poses: [[6, 5, 0], [14, 5.1, 3.14159265]]"), 100, [](World& w, int t) {
    for (int i : {0, 1}) w.SetDemand(i, t < 50 ? 1.6 : -1.6, 0.0);
  });
  EXPECT_GT(run.free_robot_ticks, 40);
  EXPECT_GT(run.stalled_robot_ticks, 40);
  EXPECT_LT(run.max_position_error_m, 0.01);
  EXPECT_LT(run.max_angle_error_rad, 0.01);
}

// Until the first touch anywhere in a crowd, every robot moves as in Box2D, bit for bit (after
// it, rounding differences like the head-on one's spread).
TEST(FreeMotion, ACrowdMovesAsInBox2DBitForBitUntilItsFirstTouch) {
  for (const double speed : {1.6, 4.0}) {
    const Paired run = RunPaired(Hall(20, speed), 300, Weave(2.0));
    ASSERT_GT(run.first_touch, 5) << speed;
    EXPECT_TRUE(run.first_difference < 0 || run.first_difference >= run.first_touch) << speed;
    EXPECT_GT(run.free_robot_ticks, 20 * 300 / 5) << speed;
  }
}

// The margin is safe: with Box2D solving everyone (physics.free_kinematics off), no robot that
// World found free touched anything in its tick, in crowds pushing into each other, at Pioneer
// speed (1 step per tick) and at the paper worlds' 4 m/s (2 steps).
TEST(FreeMotion, FreeRobotsTouchNothingInTheirTick) {
  for (const double speed : {1.6, 4.0}) {
    WorldDef def = Hall(200, speed);
    def.physics.free_kinematics = false;
    World world(def, 3);
    const auto drive = Weave(0.5);
    int free = 0, stalled = 0;
    for (int t = 0; t < 300; ++t) {
      drive(world, t);
      world.Step();
      for (int i = 0; i < world.robot_count(); ++i) {
        free += world.free_robots()[i];
        stalled += world.robot(i).stalled;
        ASSERT_FALSE(world.free_robots()[i] && world.robot(i).stalled) << "robot " << i << ", tick " << t;
      }
    }
    EXPECT_GT(free, 200 * 300 / 40) << speed;
    EXPECT_GT(stalled, 200 * 300 / 10) << speed;
  }
}

}  // namespace
}  // namespace arena
