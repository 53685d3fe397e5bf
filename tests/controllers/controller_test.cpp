#include "controller.h"

#include <gtest/gtest.h>

#include <numbers>

namespace arena::controllers {
namespace {

protocol::Sensor Reading(int64_t tick, double x, double y, double heading, bool loaded) {
  protocol::Sensor s;
  s.tick = tick;
  s.time_s = 0.1 * tick;
  s.position_m = std::array<double, 2>{x, y};
  s.heading_rad = heading;
  s.speed_mps = 1.0;
  s.turn_rate_radps = 0.0;
  s.sonar_m.emplace();
  s.sonar_m->fill(5.0);
  s.home_bearing_rad = std::numbers::pi;  // home behind
  s.goal_bearing_rad = 0.5;               // goal ahead-left
  s.loaded = loaded;
  return s;
}

TEST(Controller, DirectedFollowsTheLandmarkBearing) {
  Controller c(Kind::kDirected, {}, 1);
  const auto out = c.Step(Reading(0, 0, 0, 0.0, false), {});
  EXPECT_GT(out.command.turn_rate_radps, 0.0) << "turns left toward the goal";
  const auto home = c.Step(Reading(1, 0, 0, 0.0, true), {});
  EXPECT_NE(home.command.turn_rate_radps, 0.0) << "loaded: turns round toward home";
  EXPECT_EQ(c.stats().random_walk_ticks, 0);
}

TEST(Controller, AntDropsCrumbsAndAnnouncesAtTheGoalAndHome) {
  ControllerParams p;
  p.ant.crumb_interval_s = 0.5;
  Controller c(Kind::kAnt, p, 1);
  for (int t = 0; t < 20; ++t) EXPECT_TRUE(c.Step(Reading(t, 0.1 * t, 0, 0.0, false), {}).announce.empty());
  EXPECT_EQ(c.stats().crumbs_dropped, 4) << "at 0, 0.5, 1.0, 1.5 s";
  EXPECT_EQ(c.stats().no_crumb_ticks, 20) << "no crumbs yet: RandomWalk";
  // reaching the goal loads a unit: the private list goes out and is cleared
  const auto at_goal = c.Step(Reading(20, 2.0, 0, 0.0, true), {});
  ASSERT_EQ(at_goal.announce.size(), 5u);
  EXPECT_DOUBLE_EQ(at_goal.announce[0].time_s, 0.0);
  // on the way home, crumbs are stored reversed so that every crumb points goal-ward
  const auto home = c.Step(Reading(25, 1.0, 0, std::numbers::pi, true), {});
  (void)home;
  const auto at_home = c.Step(Reading(30, 0.0, 0, std::numbers::pi, false), {});
  ASSERT_FALSE(at_home.announce.empty());
  for (const auto& crumb : at_home.announce) EXPECT_NEAR(std::abs(Wrap(crumb.heading_rad)), 0.0, 1e-9);
}

TEST(Ant, FollowsTheMeanOfNearbyCrumbsOrItsOppositeWhenLoaded) {
  Controller c(Kind::kAnt, {}, 1);
  protocol::CrumbDatagram d;
  d.crumbs = {{5.0, 5.0, 1.0, 0.0}, {5.5, 5.0, 1.2, 0.5}};
  c.Step(Reading(0, 5.0, 5.2, 1.1, false), {d});
  EXPECT_EQ(c.stats().crumbs_received, 2);
  EXPECT_EQ(c.stats().random_walk_ticks, 0) << "crumbs near: follow them";
  // the opposite heading when loaded: a big error, so it turns in place
  const auto out = c.Step(Reading(1, 5.0, 5.2, 1.1, true), {});
  EXPECT_DOUBLE_EQ(out.command.speed_mps, 0.0);
  EXPECT_NE(out.command.turn_rate_radps, 0.0);
  // far from every crumb: RandomWalk, counted as "no crumbs"
  c.Step(Reading(2, 20.0, 20.0, 0.0, false), {});
  EXPECT_EQ(c.stats().no_crumb_ticks, 1);
  const auto report = c.Report();
  EXPECT_NEAR(report.at("random_walk_no_crumbs_fraction"), 1.0 / 3.0, 1e-12);
}

TEST(Ant, CrumbsEvaporateTwentySecondsAfterArrival) {
  Controller c(Kind::kAnt, {}, 1);
  protocol::CrumbDatagram d;
  d.crumbs = {{5.0, 5.0, 1.0, 0.0}};
  c.Step(Reading(10, 5.0, 5.0, 1.0, false), {d});  // arrives at 1.0 s
  c.Step(Reading(209, 5.0, 5.0, 1.0, false), {});  // 20.9 s: alive
  EXPECT_EQ(c.stats().no_crumb_ticks, 0);
  c.Step(Reading(210, 5.0, 5.0, 1.0, false), {});  // 21.0 s: gone
  EXPECT_EQ(c.stats().no_crumb_ticks, 1);
}

TEST(Random, IsRandomWalkAlone) {
  Controller c(Kind::kRandom, {}, 1);
  for (int t = 0; t < 10; ++t) c.Step(Reading(t, 0, 0, 0, false), {});
  EXPECT_EQ(c.stats().random_walk_ticks, 10);
  EXPECT_EQ(c.stats().frustration_ticks, 0);
}

TEST(Directed, FrustrationLatchesRandomWalkWhenStuck) {
  Controller c(Kind::kDirected, {}, 1);
  int64_t t = 0;
  for (; t < 10; ++t) {
    auto s = Reading(t, 0, 0, 0.5, false);  // facing the goal, but not moving
    s.speed_mps = 0.0;
    c.Step(s, {});
  }
  auto s = Reading(t, 0, 0, 0.5, false);
  s.speed_mps = 0.0;
  c.Step(s, {});
  EXPECT_EQ(c.stats().frustration_ticks, 1) << "1 s of no speed";
  for (++t; t < 40; ++t) c.Step(Reading(t, 0, 0, 0.5, false), {});
  EXPECT_EQ(c.stats().frustration_ticks, 30) << "3 s of RandomWalk";
}

TEST(Ant, AnnouncesTheCrumbsOfTheLastSpanOfPathTime) {
  ControllerParams p;
  p.ant.announce_span_s = 25.0;  // 25 s of path at 0.5 s per crumb: 50 crumbs
  Controller c(Kind::kAnt, p, 1);
  for (int t = 0; t < 1000; ++t) c.Step(Reading(t, 0.01 * t, 0, 0.0, false), {});  // 100 s: 200 crumbs
  const auto out = c.Step(Reading(1000, 10.0, 0, 0.0, true), {});
  ASSERT_EQ(out.announce.size(), 50u);
  EXPECT_DOUBLE_EQ(out.announce.back().time_s, 100.0) << "the newest are kept";
  EXPECT_DOUBLE_EQ(out.announce.front().time_s, 75.5);
}

TEST(Ant, AnnouncesTheCompletePrivateListWithoutASpan) {
  ControllerParams p;
  p.ant.announce_span_s = 0.0;
  Controller c(Kind::kAnt, p, 1);
  for (int t = 0; t < 1000; ++t) c.Step(Reading(t, 0.01 * t, 0, 0.0, false), {});
  EXPECT_EQ(c.Step(Reading(1000, 10.0, 0, 0.0, true), {}).announce.size(), 201u);
}

}  // namespace
}  // namespace arena::controllers
