#include "metrics_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "net_test_world.h"

namespace arena::net {
namespace {

using nlohmann::json;

TEST(MetricsWriter, PercentilesOfTheSamples) {
  const json p = Percentiles({5, 1, 4, 2, 3, 10, 6, 8, 7, 9, 0});
  EXPECT_EQ(p["p50"], 5.0);
  EXPECT_EQ(p["p90"], 9.0);
  EXPECT_EQ(p["p99"], 10.0);
  EXPECT_EQ(p["max"], 10.0);
  EXPECT_EQ(p["ticks"], 11);
  EXPECT_EQ(Percentiles({2.5})["p50"], 2.5);
}

TEST(MetricsWriter, TheDocumentSaysWhatHappened) {
  World world(testing::NetRoom(2), 3);
  for (int i = 0; i < 10; ++i) world.Step();
  ServerOptions options;
  options.world_name = "room";
  options.seed = 3;
  std::vector<RobotRecord> records(2);
  records[0] = {"ant", true, 4, "deadline", 1, {{"crumbs_announced", 7.0}}, 0};
  CrumbStats crumbs;
  crumbs.rejected_copies = 2;
  SessionStats sessions;
  sessions.rate_limited = 9;
  const std::vector<double> work = {1.0, 2.0};
  const RunSummary run{options,      world,  "abc", "time_limit", records, 1,  0.5,
                       std::nullopt, crumbs, 3,     sessions,     4,       {}, work};
  const json m = MetricsJson(run);
  EXPECT_EQ(m["world"], "room");
  EXPECT_EQ(m["run"], "abc");
  EXPECT_EQ(m["mode"], "lockstep");
  EXPECT_EQ(m["end_reason"], "time_limit");
  EXPECT_EQ(m["ticks"], 10);
  EXPECT_EQ(m["state_hash"], std::to_string(world.StateHash()));
  EXPECT_DOUBLE_EQ(m["real_time_factor"].get<double>(), world.time_s() / 0.5);
  EXPECT_EQ(m["broken_robots"], 1);
  EXPECT_EQ(m["robots_claimed"], 1);
  EXPECT_EQ(m["crumb_channel"]["datagrams_stored"], 3);
  EXPECT_EQ(m["crumb_channel"]["rejected_copies"], 2);
  EXPECT_EQ(m["sessions"]["refused_connections"], 4);
  EXPECT_EQ(m["sessions"]["rate_limited"], 9);
  EXPECT_EQ(m["deliveries"], 0);
  EXPECT_TRUE(m["time_to_first_goal_s"].is_null());
  EXPECT_EQ(m["window_complete"], false) << "no goal, so no window";
  const json& r0 = m["per_robot"][0];
  EXPECT_EQ(r0["controller"], "ant");
  EXPECT_EQ(r0["broken_tick"], 4);
  EXPECT_DOUBLE_EQ(r0["broken_time_s"].get<double>(), 4 * world.def().physics.tick_s);
  EXPECT_EQ(r0["broken_reason"], "deadline");
  EXPECT_EQ(r0["report"]["crumbs_announced"], 7.0);
  EXPECT_FALSE(m["per_robot"][1].contains("broken_tick"));
  EXPECT_FALSE(m.contains("tick_lateness_ms")) << "lockstep has no lateness";
  EXPECT_EQ(m["tick_work_ms"]["ticks"], 2);
}

TEST(MetricsWriter, WritesParseableJsonAndSaysWhenItCannot) {
  const auto dir = std::filesystem::temp_directory_path() / ("arena_metrics_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = (dir / "m.json").string();
  ASSERT_TRUE(WriteJsonFile(path, json{{"a", 1}}, 2, "metrics"));
  std::ifstream in(path);
  EXPECT_EQ(json::parse(in)["a"], 1);
  EXPECT_FALSE(WriteJsonFile((dir / "missing" / "m.json").string(), json{}, 2, "metrics"));
  EXPECT_EQ(CrumbsJson(std::vector<CrumbMark>{{Vec2(1, 2), 0.5}}).dump(), "[[1.0,2.0,0.5]]");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace arena::net
