#include "arena/core/map.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "arena/core/error.h"
#include "fifo.h"

namespace arena {
namespace {

namespace fs = std::filesystem;

// a temporary directory per test, removed afterwards
class MapFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("arena_map_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& bytes) {
    std::ofstream(dir_ / name, std::ios::binary) << bytes;
    return dir_ / name;
  }
  // a binary PGM: rows top to bottom, 0 = black
  fs::path Pgm(const std::string& name, int w, int h, const std::vector<uint8_t>& pixels) {
    std::string bytes = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
    bytes.append(pixels.begin(), pixels.end());
    return Write(name, bytes);
  }
  fs::path dir_;
};

TEST_F(MapFiles, PgmTopRowIsPlusY) {
  // 3x2 image: the top row is all black, the bottom row white except its last pixel
  const fs::path p = Pgm("a.pgm", 3, 2, {0, 0, 0, 255, 255, 0});
  BitmapDef def{p, 0.5, Vec2(1.0, 2.0)};
  def.occupied_thresh = def.free_thresh = 0.5;
  const OccupancyGrid g = LoadBitmap(def);
  ASSERT_EQ(g.width, 3);
  ASSERT_EQ(g.height, 2);
  EXPECT_TRUE(g.Occupied(0, 1) && g.Occupied(1, 1) && g.Occupied(2, 1));
  EXPECT_FALSE(g.Occupied(0, 0));
  EXPECT_FALSE(g.Occupied(1, 0));
  EXPECT_TRUE(g.Occupied(2, 0));
  // origin and resolution place cells in the world
  EXPECT_TRUE(g.OccupiedAt({1.1, 2.6}));
  EXPECT_FALSE(g.OccupiedAt({1.1, 2.4}));
  EXPECT_TRUE(g.OccupiedAt({0.9, 2.4})) << "outside the grid is occupied";
  EXPECT_DOUBLE_EQ(g.width_m(), 1.5);
}

TEST_F(MapFiles, NegateFlipsColours) {
  const fs::path p = Pgm("n.pgm", 2, 1, {0, 255});
  BitmapDef def{p, 1.0};
  def.negate = true;
  const OccupancyGrid g = LoadBitmap(def);
  EXPECT_FALSE(g.Occupied(0, 0));
  EXPECT_TRUE(g.Occupied(1, 0));
}

TEST_F(MapFiles, RosYamlThresholdsAndOrigin) {
  // grey 200 -> p = 0.216: neither free (< 0.196) nor occupied: unknown counts as occupied
  Pgm("r.pgm", 4, 1, {255, 0, 200, 240});
  const fs::path yaml = Write("r.yaml",
                              "image: r.pgm\nresolution: 0.25\norigin: [-1.0, -2.0, 0.0]\nnegate: 0\n"
                              "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n");
  const OccupancyGrid g = LoadRosMap(yaml);
  ASSERT_EQ(g.width, 4);
  EXPECT_DOUBLE_EQ(g.resolution_m, 0.25);
  EXPECT_EQ(g.origin_m, Vec2(-1.0, -2.0));
  EXPECT_FALSE(g.Occupied(0, 0));
  EXPECT_TRUE(g.Occupied(1, 0));
  EXPECT_TRUE(g.Occupied(2, 0));
  EXPECT_FALSE(g.Occupied(3, 0));  // 240 -> p = 0.06
}

TEST_F(MapFiles, PngAndBmpLoad) {
  // the shipped maps are PNG; a 1x1 BMP written by hand checks the BMP path
  const std::string bmp_path = std::string(ARENA_SOURCE_DIR) + "/maps/easy.png";
  if (fs::exists(bmp_path)) {
    BitmapDef def{bmp_path, 0.1001};
    const OccupancyGrid g = LoadBitmap(def);
    EXPECT_EQ(g.width, 333);
    EXPECT_TRUE(g.Occupied(0, 0)) << "the border is black";
  }
  // 24-bit BMP, 2x1 pixels: white then black (BGR, rows padded to 4 bytes, bottom-up)
  std::string bmp = "BM";
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) bmp.push_back(char((v >> (8 * i)) & 0xff));
  };
  auto u16 = [&](uint16_t v) {
    bmp.push_back(char(v & 0xff));
    bmp.push_back(char(v >> 8));
  };
  u32(54 + 8);
  u32(0);
  u32(54);
  u32(40);
  u32(2);
  u32(1);
  u16(1);
  u16(24);
  u32(0);
  u32(8);
  u32(2835);
  u32(2835);
  u32(0);
  u32(0);
  bmp += std::string("\xff\xff\xff\x00\x00\x00\x00\x00", 8);
  const OccupancyGrid g = LoadBitmap({Write("b.bmp", bmp), 1.0});
  EXPECT_FALSE(g.Occupied(0, 0));
  EXPECT_TRUE(g.Occupied(1, 0));
}

TEST_F(MapFiles, BadInputsNameTheFileAndProblem) {
  auto expect_error = [](auto&& load, const std::string& file_part, const std::string& problem_part) {
    try {
      load();
      ADD_FAILURE() << "no error for " << file_part;
    } catch (const LoadError& e) {
      EXPECT_NE(std::string(e.what()).find(file_part), std::string::npos) << e.what();
      EXPECT_NE(e.problem().find(problem_part), std::string::npos) << e.what();
    }
  };
  expect_error([&] { LoadBitmap({dir_ / "missing.png", 0.1}); }, "missing.png", "not found");
  const fs::path corrupt = Write("corrupt.png", "\x89PNG\r\n\x1a\n garbage garbage");
  expect_error([&] { LoadBitmap({corrupt, 0.1}); }, "corrupt.png", "PNG");
  const fs::path text = Write("text.pgm", "hello");
  expect_error([&] { LoadBitmap({text, 0.1}); }, "text.pgm", "image");
  const fs::path ok = Pgm("ok.pgm", 1, 1, {255});
  expect_error([&] { LoadBitmap({ok, 0.0}); }, "ok.pgm", "resolution");
  expect_error([&] { LoadBitmap({ok, -3.0}); }, "ok.pgm", "resolution");
  // an absurd size fails from the header alone
  const fs::path huge = Write("huge.pgm", "P5\n100000 100000\n255\n");
  expect_error([&] { LoadBitmap({huge, 0.1}); }, "huge.pgm", "size");
  // ROS YAML problems
  expect_error([&] { LoadRosMap(Write("k.yaml", "image: ok.pgm\nresolution: 0.1\norigin: [0,0,0]\ncolour: red\n")); },
               "k.yaml", "unknown key 'colour'");
  expect_error([&] { LoadRosMap(Write("m.yaml", "image: ok.pgm\norigin: [0,0,0]\n")); }, "m.yaml", "resolution");
  expect_error([&] { LoadRosMap(Write("t.yaml", "image: ok.pgm\nresolution: fast\norigin: [0,0,0]\n")); }, "t.yaml",
               "bad value");
  expect_error([&] { LoadRosMap(Write("y.yaml", "image: [unclosed\n")); }, "y.yaml", "YAML");
  expect_error([&] { LoadRosMap(Write("i.yaml", "image: nope.pgm\nresolution: 0.1\norigin: [0,0,0]\n")); }, "nope.pgm",
               "not found");
  expect_error([&] { LoadRosMap(Write("r.yaml", "image: ok.pgm\nresolution: 0.1\norigin: [0,0,0.5]\n")); }, "r.yaml",
               "rotated");
}

TEST_F(MapFiles, SizeErrorsNameTheLimitThatApplies) {
  auto problem = [](const fs::path& p) {
    try {
      LoadBitmap({p, 0.1});
    } catch (const LoadError& e) {
      return e.problem();
    }
    return std::string("no error");
  };
  // within the per-side limit, over the cell limit
  EXPECT_EQ(problem(Write("square.pgm", "P5\n20000 20000\n255\n")),
            "image size 20000x20000 has 400000000 cells, at most 268435456");
  EXPECT_EQ(problem(Write("long.pgm", "P5\n70000 1\n255\n")),
            "image size 70000x1 is outside the accepted 1..65536 per side");
}

TEST_F(MapFiles, NonRegularFilesAreRefused) {
  const testing::Fifo image(dir_ / "fifo.pgm");
  try {
    LoadBitmap({image.path(), 0.1});
    ADD_FAILURE() << "a FIFO was read as an image";
  } catch (const LoadError& e) {
    EXPECT_EQ(e.problem(), "map image is not a regular file");
  }
  EXPECT_FALSE(image.opened());
  const testing::Fifo yaml(dir_ / "fifo.yaml");
  try {
    LoadRosMap(yaml.path());
    ADD_FAILURE() << "a FIFO was read as a ROS map";
  } catch (const LoadError& e) {
    EXPECT_EQ(e.problem(), "map YAML is not a regular file");
  }
  EXPECT_FALSE(yaml.opened());
  try {
    LoadBitmap({dir_, 0.1});
    ADD_FAILURE() << "a directory was read as an image";
  } catch (const LoadError& e) {
    EXPECT_EQ(e.problem(), "map image is not a regular file");
  }
  // a name the system refuses is a LoadError too, not a filesystem_error
  const fs::path too_long = dir_ / std::string(5000, 'x');
  try {
    LoadBitmap({too_long, 0.1});
    ADD_FAILURE() << "a 5000-byte name was accepted";
  } catch (const LoadError& e) {
    EXPECT_EQ(e.problem(), "map image cannot be read: File name too long");
  }
}

TEST_F(MapFiles, OnlyTheDocumentedFormatsReachTheDecoder) {
  // a PPM header that crashed stb_image's decoder (found by fuzz_map_image)
  const fs::path ppm = Write("c.ppm", std::string("P6\t3 30003 3000&\0\0\b", 19));
  try {
    LoadBitmap({ppm, 0.1});
    ADD_FAILURE() << "a PPM was decoded";
  } catch (const LoadError& e) {
    EXPECT_EQ(e.problem(), "not a PNG, PGM or BMP image");
  }
  const fs::path deep = Write("d.pgm", "P5\n1 1\n65535\n\xff\xff");
  try {
    LoadBitmap({deep, 0.1});
    ADD_FAILURE() << "a 16-bit PGM was decoded";
  } catch (const LoadError& e) {
    EXPECT_EQ(e.problem(), "16-bit images are not supported (8-bit grey or colour)");
  }
}

TEST_F(MapFiles, RosOriginMustBeFinite) {
  Pgm("ok.pgm", 1, 1, {255});
  const fs::path yaml = Write("n.yaml", "image: ok.pgm\nresolution: 0.1\norigin: [.nan, 0, 0]\n");
  try {
    LoadRosMap(yaml);
    ADD_FAILURE() << "a NaN origin was accepted";
  } catch (const LoadError& e) {
    EXPECT_EQ(e.file(), yaml.string()) << "the YAML is wrong, not the image";
    EXPECT_EQ(e.problem(), "key 'origin': not finite");
  }
}

TEST(GridFromAscii, EmptyTextHasNoCells) {
  EXPECT_THROW(GridFromAscii("", 1.0), LoadError);
  EXPECT_THROW(GridFromAscii("\n\n", 1.0), LoadError);
  EXPECT_EQ(GridFromAscii("#.\n", 1.0).width, 2);
}

TEST(MergeOccupiedCells, RectanglesCoverTheGridExactly) {
  const OccupancyGrid g = GridFromAscii(
      "##....##\n"
      "##..####\n"
      "...#....\n"
      "...#..#.\n"
      "########\n",
      0.1);
  const auto rects = MergeOccupiedCells(g);
  std::vector<int> covered(g.cells.size(), 0);
  for (const CellRect& r : rects)
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1; ++x) ++covered[y * g.width + x];
  for (size_t i = 0; i < covered.size(); ++i) EXPECT_EQ(covered[i], g.cells[i]) << "cell " << i;
  EXPECT_LT(rects.size(), 10u) << "runs are merged";
}

TEST(MergeOccupiedCells, RandomGridsAreCoveredExactly) {
  for (int seed = 0; seed < 20; ++seed) {
    OccupancyGrid g;
    g.width = 37;
    g.height = 23;
    g.cells.resize(g.width * g.height);
    uint64_t s = seed * 7919 + 1;
    for (auto& c : g.cells) c = ((s = s * 6364136223846793005ull + 1442695040888963407ull) >> 60) < 6;
    std::vector<int> covered(g.cells.size(), 0);
    for (const CellRect& r : MergeOccupiedCells(g))
      for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) ++covered[y * g.width + x];
    for (size_t i = 0; i < covered.size(); ++i) ASSERT_EQ(covered[i], g.cells[i]) << "seed " << seed;
  }
}

TEST(ClearanceField, MatchesBruteForce) {
  const OccupancyGrid g = GridFromAscii(
      "..........\n"
      "....#.....\n"
      "..........\n"
      "..........\n"
      "........#.\n"
      "..........\n",
      1.0);
  const auto field = ClearanceField(g);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      double best = 1e9;
      for (int oy = -1; oy <= g.height; ++oy)
        for (int ox = -1; ox <= g.width; ++ox)
          if (g.Occupied(ox, oy))
            best = std::min(best, std::hypot(std::max(0, std::abs(ox - x) - 1), std::max(0, std::abs(oy - y) - 1)));
      EXPECT_EQ(field[y * g.width + x], int(std::floor(best))) << x << "," << y;
    }
}

}  // namespace
}  // namespace arena
