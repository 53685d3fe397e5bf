#include "arena/record/recording.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>

#include "arena/core/world.h"

namespace arena {
namespace {

namespace fs = std::filesystem;

constexpr const char* kWorld = R"(
map:
  ascii: |
    ####################
    #..................#
    #..................#
    #.....####.........#
    #..................#
    #..................#
    #..................#
    ####################
  resolution_m: 0.5
zones:
  - {name: home, min_m: [0.5, 0.5], max_m: [4, 3.5]}
  - {name: goal, min_m: [7, 0.5], max_m: [9.5, 3.5]}
robots:
  count: 3
noise:
  position_variance_m2: 0.5
)";

class RecordingTest : public ::testing::Test {
 protected:
  fs::path path_ = fs::temp_directory_path() / ("recording_test_" + std::to_string(::getpid()) + ".jsonl.gz");
  void TearDown() override { fs::remove(path_); }

  // a run of 60 ticks with turning robots and crumbs that come and go; returns its snapshots
  std::vector<Snapshot> Record(int ticks, bool close) {
    World world(ParseWorld(kWorld, ".", "maps/box.yaml"), 7);
    RecordingWriter writer(path_, world.def(), {"box", "run1", "lockstep", 7});
    std::vector<Snapshot> written;
    std::vector<CrumbMark> crumbs;
    for (int t = 0; t < ticks; ++t) {
      for (int i = 0; i < world.robot_count(); ++i) world.SetDemand(i, 0.3 + 0.1 * i, 0.7 - 0.4 * i);
      world.Step();
      if (t % 3 == 0) crumbs.push_back({world.robot(t % 3).position_m, world.robot(t % 3).angle_rad + 1e-7 * t});
      if (t % 7 == 0 && crumbs.size() > 2) crumbs.erase(crumbs.begin() + 1);  // not only the oldest go
      written.push_back(TakeSnapshot(world, crumbs));
      writer.Write(written.back());
    }
    if (close) writer.Close("time_limit");
    return written;
  }
};

void ExpectSame(const Snapshot& a, const Snapshot& b) {
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_EQ(a.robots, b.robots) << "tick " << a.tick;
  EXPECT_EQ(a.crumbs, b.crumbs) << "tick " << a.tick;
  EXPECT_EQ(a.deliveries, b.deliveries);
  EXPECT_EQ(a.first_goal_s, b.first_goal_s);
  EXPECT_EQ(a.first_goal_robot, b.first_goal_robot);
}

TEST_F(RecordingTest, ReadsBackEveryTickExactly) {
  const auto written = Record(60, true);
  const Recording rec = ReadRecording(path_);
  EXPECT_EQ(rec.info.world_name, "box");
  EXPECT_EQ(rec.info.seed, 7u);
  EXPECT_EQ(rec.end_reason, "time_limit");
  EXPECT_FALSE(rec.truncated);
  ASSERT_EQ(rec.ticks.size(), written.size());
  for (size_t i = 0; i < written.size(); ++i) ExpectSame(rec.ticks[i], written[i]);
  // the map and zones come back as drawn
  const WorldDef def = ParseWorld(kWorld, ".");
  EXPECT_EQ(rec.def.grid.cells, def.grid.cells);
  EXPECT_EQ(rec.def.grid.width, def.grid.width);
  ASSERT_EQ(rec.def.zones.size(), 2u);
  EXPECT_EQ(rec.def.zones[1].rect.max_m, def.zones[1].rect.max_m);
  EXPECT_EQ(TickIndex(rec, 30), 29u);
  EXPECT_EQ(TickIndex(rec, 0), 0u);
  EXPECT_EQ(TickIndex(rec, 1000), 59u);
}

TEST_F(RecordingTest, AKilledRunLeavesTheTicksBeforeTheCut) {
  const auto written = Record(40, true);
  // cut the file in the middle of its compressed stream, as a kill between flushes leaves it
  const auto size = fs::file_size(path_);
  fs::resize_file(path_, size / 2);
  const Recording rec = ReadRecording(path_);
  EXPECT_TRUE(rec.truncated);
  EXPECT_FALSE(rec.end_reason);
  ASSERT_LT(rec.ticks.size(), written.size());
  for (size_t i = 0; i < rec.ticks.size(); ++i) ExpectSame(rec.ticks[i], written[i]);
}

TEST_F(RecordingTest, RefusesAnotherVersionAndNamesTheFile) {
  gzFile gz = gzopen(path_.c_str(), "wb");
  const std::string line = R"({"format":"arena-recording","version":99})"
                           "\n";
  gzwrite(gz, line.data(), unsigned(line.size()));
  gzclose(gz);
  try {
    ReadRecording(path_);
    FAIL() << "read a version 99 recording";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path_.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("version 99"), std::string::npos) << e.what();
  }
}

TEST_F(RecordingTest, RefusesAFileThatIsNoRecording) {
  std::ofstream(path_) << "hello\n";
  EXPECT_THROW(ReadRecording(path_), std::runtime_error);
}

}  // namespace
}  // namespace arena
