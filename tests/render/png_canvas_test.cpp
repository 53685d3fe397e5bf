#include "arena/render/png_canvas.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "arena/core/world.h"

namespace arena {
namespace {

namespace fs = std::filesystem;

// 10 m x 5 m, a wall block in the top-right corner, one robot facing +x
WorldDef Scene() {
  return ParseWorld(R"(
map:
  ascii: |
    ........##
    ........##
    ..........
    ..........
    ..........
  resolution_m: 1.0
zones:
  - {name: home, min_m: [0, 0], max_m: [2, 2]}
robots:
  poses: [[5.0, 2.5, 0.0]]
)",
                    ".");
}

TEST(PngCanvas, ScreenshotShowsMapZonesRobotsAndCrumbs) {
  World world(Scene(), 1);
  const fs::path path = fs::temp_directory_path() / ("arena_png_" + std::to_string(::getpid()) + ".png");
  const std::vector<CrumbMark> crumbs = {{Vec2(2.5, 4.5), 0.0}};
  SaveScreenshot(world, {.sonar = true, .crumbs = crumbs, .caption = "test"}, path, 20.0);
  const cv::Mat img = cv::imread(path.string());
  fs::remove(path);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 200);
  EXPECT_EQ(img.rows, 100);
  auto at = [&](double x, double y) { return img.at<cv::Vec3b>(int(100 - y * 20), int(x * 20)); };
  EXPECT_EQ(at(9.5, 4.5), cv::Vec3b(150, 150, 150)) << "occupied cells are grey";
  EXPECT_EQ(at(7.0, 1.0), cv::Vec3b(0, 0, 0)) << "free space is black";
  const cv::Vec3b robot = at(4.85, 2.4);
  EXPECT_GT(robot[0], 150) << "the unloaded robot is drawn in light blue (BGR)";
  EXPECT_GT(at(2.5, 4.5)[1], 150) << "a crumb is a light dash";
}

TEST(PngCanvas, ALabelReadsOverAnythingDrawnUnderIt) {
  // white letters over a white robot-sized patch: without the halo the patch would stay all white
  PngCanvas canvas(Rect{Vec2(0, 0), Vec2(10, 5)}, 20.0);
  canvas.Rectangle(Rect{Vec2(0, 2), Vec2(6, 4)}, {255, 255, 255}, true);
  canvas.Text(Vec2(0.5, 2.5), "t=141 s", {255, 255, 255});
  const cv::Mat img(canvas.height_px(), canvas.width_px(), CV_8UC3, const_cast<unsigned char*>(canvas.bgr()));
  int dark = 0, light = 0;
  for (int row = 40; row < 60; ++row)  // 2.0-3.0 m up, within the patch: the label and below it
    for (int col = 10; col < 110; ++col) {
      const cv::Vec3b p = img.at<cv::Vec3b>(row, col);
      dark += p[0] < 60 && p[1] < 60 && p[2] < 60;
      light += p[0] > 200 && p[1] > 200 && p[2] > 200;
    }
  EXPECT_GT(dark, 100) << "the letters' dark halo";
  EXPECT_GT(light, 1000) << "the patch around the label stays as drawn";
}

TEST(VideoRecorder, WritesOneFramePerTick) {
  World world(Scene(), 1);
  const fs::path path = fs::temp_directory_path() / ("arena_video_" + std::to_string(::getpid()) + ".avi");
  {
    VideoRecorder video(path, world.def().grid.Bounds(), 10.0, 20.0);
    for (int t = 0; t < 12; ++t) {
      world.SetDemand(0, 1.0, 0.0);
      world.Step();
      video.AddFrame(world, {});
    }
    EXPECT_EQ(video.frames(), 12);
  }
  cv::VideoCapture read(path.string());
  ASSERT_TRUE(read.isOpened());
  EXPECT_EQ(int(read.get(cv::CAP_PROP_FRAME_COUNT)), 12);
  EXPECT_NEAR(read.get(cv::CAP_PROP_FPS), 10.0, 1e-6);
  cv::Mat frame;
  int frames = 0;
  while (read.read(frame)) {
    ++frames;
    ASSERT_EQ(frame.cols, 200);
    ASSERT_EQ(frame.rows, 100);
    // the picture's colours, within JPEG's loss: grey walls, black free space
    auto at = [&](double x, double y) { return frame.at<cv::Vec3b>(int(100 - y * 20), int(x * 20)); };
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(at(9.5, 4.5)[c], 150, 12) << "frame " << frames;
      EXPECT_LE(at(7.0, 1.0)[c], 12) << "frame " << frames;
    }
  }
  EXPECT_EQ(frames, 12);
  fs::remove(path);
}

TEST(VideoRecorder, AnUnwritablePathIsAnError) {
  World world(Scene(), 1);
  EXPECT_THROW(VideoRecorder("/no/such/dir/v.avi", world.def().grid.Bounds(), 10.0), std::runtime_error);
  EXPECT_THROW(SaveScreenshot(world, {}, "/no/such/dir/s.png"), std::runtime_error);
}

}  // namespace
}  // namespace arena
