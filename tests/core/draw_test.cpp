#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "arena/core/canvas.h"
#include "arena/core/world.h"

namespace arena {
namespace {

// a canvas that keeps the labels it is given, so the test reads what a picture would print
class TextCanvas : public Canvas {
 public:
  void Grid(const OccupancyGrid&, Color, Color) override {}
  void Rectangle(const Rect&, Color, bool) override {}
  void Polygon(std::span<const Vec2>, Color, Color) override { last_shape = ++calls; }
  void Line(const Vec2&, const Vec2&, Color, double) override { last_shape = ++calls; }
  void Text(const Vec2&, const std::string& text, Color) override {
    texts.push_back(text);
    first_text = first_text ? first_text : ++calls;
  }
  std::vector<std::string> texts;
  int calls = 0, last_shape = 0, first_text = 0;  // the place of each kind of call among all
};

constexpr const char* kWorld = R"(
map:
  ascii: |
    ..........
    ..........
    ..........
  resolution_m: 1.0
zones:
  - {name: home, min_m: [0, 0], max_m: [2, 2]}
  - {name: goal, min_m: [8, 1], max_m: [10, 3]}
robots:
  poses: [[5.0, 1.5, 0.0]]
)";

TEST(WorldName, IsTheFileStemNotItsPath) {
  EXPECT_EQ(WorldName(ParseWorld(kWorld, ".", "some/checkout/maps/easy.yaml")), "easy");
  EXPECT_EQ(WorldName(ParseWorld(kWorld, ".", "hard.yaml")), "hard");
  EXPECT_EQ(WorldName(ParseWorld(kWorld, ".")), "inline");
}

TEST(DrawWorld, FinalPictureTitleNamesTheWorldNotItsPath) {
  World world(ParseWorld(kWorld, ".", "some/checkout/maps/easy.yaml"), 1);
  for (int t = 0; t < 12; ++t) world.Step();
  TextCanvas canvas;
  DrawOptions options;
  options.caption = FinalCaption(world);
  DrawWorld(world, canvas, options);
  // the zone labels, then the caption last
  ASSERT_EQ(canvas.texts.size(), 3u);
  EXPECT_EQ(canvas.texts[0], "home");
  EXPECT_EQ(canvas.texts[1], "goal");
  EXPECT_EQ(canvas.texts[2], "easy  t=1 s  deliveries=0");
  EXPECT_GT(canvas.first_text, canvas.last_shape) << "a robot or crumb drawn after a label could hide it";
}

}  // namespace
}  // namespace arena
