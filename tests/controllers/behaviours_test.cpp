#include "behaviours.h"

#include <gtest/gtest.h>

#include <numbers>

namespace arena::controllers {
namespace {

Percept Clear(double heading = 0.0) {
  Percept p;
  p.heading_rad = heading;
  p.speed_mps = 1.0;
  p.sonar_m.fill(5.0);
  return p;
}

TEST(Wrap, IntoMinusPiPi) {
  EXPECT_NEAR(Wrap(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(Wrap(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(Wrap(2.5 * std::numbers::pi), 0.5 * std::numbers::pi, 1e-12);
}

TEST(FollowHeading, TurnsInPlaceThenGoesStraight) {
  MotionParams p;
  FollowHeading follow(p);
  // a large error: turn (left, the shorter way) without moving
  Command c = follow.Step(Clear(0.0), 1.0);
  EXPECT_DOUBLE_EQ(c.speed_mps, 0.0);
  EXPECT_GT(c.turn_rate_radps, 0.0);
  // the shorter way across +-pi: from 3 rad to -3 rad is +0.28 rad, a left turn
  EXPECT_GT(follow.Step(Clear(3.0), -3.0).turn_rate_radps, 0.0);
  // a small error: forward at cruise speed with a small correction
  c = follow.Step(Clear(0.0), -0.1);
  EXPECT_DOUBLE_EQ(c.speed_mps, p.cruise_speed_mps);
  EXPECT_LT(c.turn_rate_radps, 0.0);
  EXPECT_GT(c.turn_rate_radps, -0.5);
}

TEST(SteerToAvoid, SteersAwayAndStops) {
  MotionParams p;
  SteerToAvoid avoid(p);
  const Command straight{p.cruise_speed_mps, 0.0};
  // obstacle on the left (+15, +30 deg): steer right, keep moving
  Percept s = Clear();
  s.sonar_m[5] = 1.0;
  Command c = avoid.Apply(s, straight);
  EXPECT_LT(c.turn_rate_radps, 0.0);
  EXPECT_GT(c.speed_mps, 0.0);
  // obstacle on the right: steer left
  s = Clear();
  s.sonar_m[1] = 1.0;
  EXPECT_GT(avoid.Apply(s, straight).turn_rate_radps, 0.0);
  // close to the side only (+-90 deg)
  s = Clear();
  s.sonar_m[0] = 0.6;
  EXPECT_GT(avoid.Apply(s, straight).turn_rate_radps, 0.0);
  // both sides: away from the nearer one
  s = Clear();
  s.sonar_m[4] = 0.9;
  s.sonar_m[2] = 1.3;
  EXPECT_LT(avoid.Apply(s, straight).turn_rate_radps, 0.0);
  // close in front: stop
  s = Clear();
  s.sonar_m[3] = 0.6;
  EXPECT_DOUBLE_EQ(avoid.Apply(s, straight).speed_mps, 0.0);
  // nothing near: the command passes unchanged
  c = avoid.Apply(Clear(), {1.0, 0.2});
  EXPECT_DOUBLE_EQ(c.speed_mps, 1.0);
  EXPECT_DOUBLE_EQ(c.turn_rate_radps, 0.2);
}

TEST(SteerToAvoid, StopsToSteerWhenAsked) {
  MotionParams p;
  p.steer_stop = true;
  SteerToAvoid avoid(p);
  Percept s = Clear();
  s.sonar_m[5] = 1.0;
  const Command c = avoid.Apply(s, {p.cruise_speed_mps, 0.0});
  EXPECT_LT(c.turn_rate_radps, 0.0) << "still steers right";
  EXPECT_DOUBLE_EQ(c.speed_mps, 0.0) << "but stands while it does";
}

TEST(RandomWalk, ForwardUntilAnObstacleThenTurnsToARandomHeading) {
  MotionParams p;
  RandomWalk walk(p, 7);
  Command c = walk.Step(Clear());
  EXPECT_DOUBLE_EQ(c.speed_mps, p.cruise_speed_mps);
  EXPECT_DOUBLE_EQ(c.turn_rate_radps, 0.0);
  // an obstacle ahead: turning on the spot, and still turning while the heading is far
  // from the chosen one even when the obstacle is no longer seen
  Percept s = Clear();
  s.sonar_m[3] = 0.7;
  c = walk.Step(s);
  int turning = 0;
  double heading = 0.0;
  while (c.speed_mps == 0.0 && turning < 200) {
    EXPECT_NE(c.turn_rate_radps, 0.0);
    heading = Wrap(heading + c.turn_rate_radps * 0.1);
    c = walk.Step(Clear(heading));
    ++turning;
  }
  EXPECT_LT(turning, 200) << "reaches its random heading";
  EXPECT_DOUBLE_EQ(c.speed_mps, p.cruise_speed_mps);
  // the random headings are spread out
  double min = 10, max = -10;
  for (int i = 0; i < 50; ++i) {
    RandomWalk w(p, 100 + i);
    Command t = w.Step(s);
    double h = 0.0;
    while (t.speed_mps == 0.0) {
      h = Wrap(h + t.turn_rate_radps * 0.02);
      t = w.Step(Clear(h));
    }
    min = std::min(min, h);
    max = std::max(max, h);
  }
  EXPECT_LT(min, -2.0);
  EXPECT_GT(max, 2.0);
}

TEST(Frustration, LatchesRandomWalkForThreeSecondsAfterBeingSlow) {
  FrustrationParams p;  // slow < 0.15 m/s for 1 s latches 3 s
  Frustration f(p);
  double t = 0.0;
  for (; t < 0.95; t += 0.1) EXPECT_FALSE(f.Update(t, 0.0)) << t;
  EXPECT_TRUE(f.Update(1.0, 0.0)) << "slow for 1 s";
  for (t = 1.1; t < 3.95; t += 0.1) EXPECT_TRUE(f.Update(t, 2.0)) << "latched whatever the speed, t=" << t;
  EXPECT_FALSE(f.Update(4.0, 2.0)) << "released after 3 s";
  // moving again resets the patience
  EXPECT_FALSE(f.Update(4.1, 0.0));
  EXPECT_FALSE(f.Update(4.6, 1.0));
  EXPECT_FALSE(f.Update(5.0, 0.0));
  EXPECT_FALSE(f.Update(5.9, 0.0));
  EXPECT_TRUE(f.Update(6.0, 0.0));
}

}  // namespace
}  // namespace arena::controllers
