#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "arena/core/error.h"
#include "arena/core/world_def.h"
#include "fifo.h"

namespace arena {
namespace {

constexpr const char* kWorld = R"(
map:
  ascii: |
    ##########
    #........#
    #........#
    #........#
    ##########
  resolution_m: 1.0
  origin_m: [10, 20]
zones:
  - {name: home, min_m: [11, 21], max_m: [14, 24]}
  - {name: goal, min_m: [16, 21], max_m: [19, 24]}
robots:
  count: 3
  footprint_m: 0.5
  max_speed_mps: 2.0
  sensors: [position, sonar, laser]
noise:
  position_variance_m2: 4
  compass_stddev_rad: 0.1
  drift_m_per_sqrt_m: 0.05
physics:
  substeps: 5
)";

TEST(WorldFile, ParsesEveryKey) {
  const WorldDef def = ParseWorld(kWorld, ".");
  EXPECT_EQ(def.grid.width, 10);
  EXPECT_EQ(def.grid.origin_m, Vec2(10, 20));
  ASSERT_EQ(def.zones.size(), 2u);
  EXPECT_EQ(def.zones[1].name, "goal");
  EXPECT_EQ(def.zones[1].rect.max_m, Vec2(19, 24));
  EXPECT_EQ(def.robots.count, 3);
  EXPECT_DOUBLE_EQ(def.robots.footprint_m, 0.5);
  EXPECT_DOUBLE_EQ(def.robots.max_speed_mps, 2.0);
  EXPECT_DOUBLE_EQ(def.robots.max_turn_rate_radps, RobotsDef{}.max_turn_rate_radps);
  EXPECT_TRUE(def.robots.sensors.Has(SensorId::kLaser));
  EXPECT_FALSE(def.robots.sensors.Has(SensorId::kCompass));
  EXPECT_DOUBLE_EQ(def.noise.position_variance_m2, 4.0);
  EXPECT_DOUBLE_EQ(def.noise.drift_m_per_sqrt_m, 0.05);
  EXPECT_EQ(def.physics.substeps, 5);
  EXPECT_EQ(def.ZoneIndex("home"), 0);
}

TEST(WorldFile, DefaultsWhenKeysAreAbsent) {
  const WorldDef def = ParseWorld("map: {ascii: \"....\\n....\\n\", resolution_m: 2}\nrobots: {count: 0}\n", ".");
  EXPECT_DOUBLE_EQ(def.robots.footprint_m, 0.6);
  EXPECT_EQ(def.physics.substeps, PhysicsDef{}.substeps);
  EXPECT_TRUE(def.robots.sensors.Has(SensorId::kSonar));
  EXPECT_FALSE(def.robots.sensors.Has(SensorId::kLaser));
}

// the problem text of the error, which must name the world file (or the map file it names)
std::string ErrorOf(const std::string& yaml) {
  try {
    ParseWorld(yaml, ".", "test.yaml");
  } catch (const LoadError& e) {
    if (e.file() != "test.yaml") return e.file() + ": " + e.problem();
    return e.problem();
  }
  return "no error";
}

TEST(WorldFile, ErrorsNameTheKey) {
  const std::string map = "map: {ascii: \"......\\n......\\n......\\n\", resolution_m: 1}\n";
  EXPECT_NE(ErrorOf(map + "robots: {count: 1, colour: red}\n").find("unknown key 'robots.colour'"), std::string::npos);
  EXPECT_NE(ErrorOf(map + "speed: 3\n").find("unknown key 'speed'"), std::string::npos);
  EXPECT_NE(ErrorOf("robots: {count: 1}\n").find("missing key 'map'"), std::string::npos);
  EXPECT_NE(ErrorOf(map + "robots: {count: many}\n").find("robots.count"), std::string::npos);
  EXPECT_NE(ErrorOf(map + "robots: {count: 1, start_zone: nowhere}\n").find("nowhere"), std::string::npos);
  EXPECT_NE(ErrorOf(map + "physics: {substeps: -1}\n").find("physics.substeps"), std::string::npos);
  EXPECT_NE(ErrorOf(map + "noise: {position_variance_m2: -1}\n").find("position_variance_m2"), std::string::npos);
  EXPECT_NE(ErrorOf(map + "robots: {count: 0, sensors: [sonar, radar]}\n").find("radar"), std::string::npos);
  EXPECT_NE(
      ErrorOf(map + "zones: [{name: a, min_m: [0, 0], max_m: [9, 9]}]\nrobots: {count: 0}\n").find("outside the map"),
      std::string::npos);
  EXPECT_NE(ErrorOf(map + "zones: [{name: a, min_m: [2, 2], max_m: [1, 1]}]\nrobots: {count: 0}\n").find("min_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf(map + "robots: {count: 2, poses: [[1, 1, 0]]}\n").find("does not match"), std::string::npos);
  EXPECT_NE(ErrorOf("map: {image: a.png, ros: b.yaml}\n").find("exactly one"), std::string::npos);
  EXPECT_EQ(ErrorOf("map: {image: /no/such/file.png}\n"), "/no/such/file.png: map image not found");
  EXPECT_NE(ErrorOf("map: [1, 2\n").find("invalid YAML"), std::string::npos);
  std::string nine = map + "zones:\n";
  for (int i = 0; i < 9; ++i) nine += "  - {name: z" + std::to_string(i) + ", min_m: [0, 0], max_m: [1, 1]}\n";
  EXPECT_NE(ErrorOf(nine + "robots: {count: 0}\n").find("at most 8"), std::string::npos);
}

TEST(WorldFile, NamedZonesMustExist) {
  const std::string map = "map: {ascii: \"......\\n......\\n......\\n\", resolution_m: 1}\n";
  const std::string zones =
      "zones: [{name: home, min_m: [0, 0], max_m: [3, 3]}, {name: goal, min_m: [3, 0], max_m: [6, 3]}]\n";
  EXPECT_EQ(ErrorOf(map + zones + "goal_zone: gaol\nrobots: {count: 1}\n"), "key 'goal_zone': no zone named 'gaol'");
  EXPECT_EQ(ErrorOf(map + zones + "home_zone: hmoe\nrobots: {count: 1}\n"), "key 'home_zone': no zone named 'hmoe'");
  EXPECT_EQ(ErrorOf(map + zones + "robots: {count: 0, start_zone: hmoe}\n"),
            "key 'robots.start_zone': no zone named 'hmoe'");
  EXPECT_EQ(ErrorOf(map + zones + "home_zone: goal\ngoal_zone: home\nrobots: {count: 1, start_zone: goal}\n"),
            "no error");
}

TEST(WorldFile, EmptyOrOversizedAsciiMapIsAnError) {
  EXPECT_EQ(ErrorOf("map: {ascii: \"\"}\nrobots: {count: 0}\n"), "key 'map.ascii': no cells");
  EXPECT_EQ(ErrorOf("map: {ascii: \"\\n\\n\"}\nrobots: {count: 0}\n"), "key 'map.ascii': no cells");
  // 70000 columns by 2 rows: over the per-side limit; 20000 by 20000 would be over the cell limit
  const std::string wide = "map:\n  ascii: |\n    " + std::string(70000, '.') + "\n    .\nrobots: {count: 0}\n";
  EXPECT_NE(ErrorOf(wide).find("key 'map.ascii': 70000x2 cells, at most 65536 per side"), std::string::npos);
}

TEST(WorldFile, NonFiniteNumbersNameTheirKey) {
  const std::string image = std::string(ARENA_SOURCE_DIR) + "/maps/easy.png";
  EXPECT_EQ(ErrorOf("map: {image: " + image + ", origin_m: [.nan, 0]}\nrobots: {count: 0}\n"),
            "key 'map.origin_m': expected finite [x, y] in metres");
  EXPECT_EQ(ErrorOf("map: {ascii: \"..\", origin_m: [0, .inf]}\nrobots: {count: 0}\n"),
            "key 'map.origin_m': expected finite [x, y] in metres");
  EXPECT_EQ(ErrorOf("map: {ascii: \"..\"}\nrobots: {poses: [[0.5, 0.5, .nan]]}\n"),
            "key 'robots.poses': expected finite [x_m, y_m, heading_rad]");
}

TEST(WorldFile, AKeyThatIsNotANameIsALoadError) {
  EXPECT_NE(ErrorOf("map: {ascii: \"..\"}\n[1, 2]: 3\n").find("a key that is not a name (line 2)"), std::string::npos);
  EXPECT_NE(ErrorOf("map: {ascii: \"..\", {a: 1}: 2}\n").find("key 'map': a key that is not a name"),
            std::string::npos);
}

TEST(WorldFile, NonRegularWorldFileIsRefused) {
  const testing::Fifo fifo(std::filesystem::temp_directory_path() / ("arena_world_fifo_" + std::to_string(::getpid())));
  try {
    LoadWorldFile(fifo.path());
    ADD_FAILURE() << "a FIFO was read as a world file";
  } catch (const LoadError& e) {
    EXPECT_EQ(e.problem(), "world file is not a regular file");
  }
  EXPECT_FALSE(fifo.opened());
}

TEST(WorldFile, MissingFileIsAnError) {
  EXPECT_THROW(LoadWorldFile("/no/such/world.yaml"), LoadError);
  EXPECT_THROW(LoadWorldFile(std::string(5000, 'x')), LoadError);
  EXPECT_NE(ErrorOf("map: {image: " + std::string(5000, 'x') + "}\n").find("cannot be read: File name too long"),
            std::string::npos);
}

TEST(WorldFile, ShippedWorldsLoad) {
  for (const char* name : {"easy", "hard"}) {
    const WorldDef def = LoadWorldFile(std::string(ARENA_SOURCE_DIR) + "/maps/" + name + ".yaml");
    EXPECT_NEAR(def.grid.width_m(), 33.33, 0.01) << name;
    EXPECT_GE(def.ZoneIndex("home"), 0);
    EXPECT_GE(def.ZoneIndex("goal"), 0);
  }
}

}  // namespace
}  // namespace arena
