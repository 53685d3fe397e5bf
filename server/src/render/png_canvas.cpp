#include "arena/render/png_canvas.h"

#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "arena/core/snapshot.h"
#include "arena/core/world.h"
#include "mjpeg_avi.h"
#include "png_file.h"

namespace arena {

struct PngCanvas::Impl {
  Rect bounds;
  double scale;
  cv::Mat image;
  cv::Point Px(const Vec2& p) const {
    return {int(std::lround((p.x() - bounds.min_m.x()) * scale)), int(std::lround((bounds.max_m.y() - p.y()) * scale))};
  }
};

namespace {
cv::Scalar Bgr(Color c) { return {double(c.b), double(c.g), double(c.r)}; }
}  // namespace

PngCanvas::PngCanvas(const Rect& bounds, double pixels_per_m) : impl_(std::make_unique<Impl>()) {
  impl_->bounds = bounds;
  impl_->scale = pixels_per_m;
  const Vec2 size = bounds.Size() * pixels_per_m;
  impl_->image = cv::Mat(std::max(1, int(std::lround(size.y()))), std::max(1, int(std::lround(size.x()))), CV_8UC3,
                         cv::Scalar(0, 0, 0));
}

PngCanvas::~PngCanvas() = default;

void PngCanvas::Grid(const OccupancyGrid& grid, Color occupied, Color free) {
  // one pixel per cell, the top row is +y, then scaled to the canvas without smoothing
  cv::Mat cells(grid.height, grid.width, CV_8UC3);
  for (int row = 0; row < grid.height; ++row)
    for (int cx = 0; cx < grid.width; ++cx) {
      const Color c = grid.Occupied(cx, grid.height - 1 - row) ? occupied : free;
      cells.at<cv::Vec3b>(row, cx) = cv::Vec3b(c.b, c.g, c.r);
    }
  const cv::Point tl = impl_->Px({grid.origin_m.x(), grid.origin_m.y() + grid.height_m()});
  const cv::Point br = impl_->Px({grid.origin_m.x() + grid.width_m(), grid.origin_m.y()});
  cv::Mat scaled;
  cv::resize(cells, scaled, cv::Size(br.x - tl.x, br.y - tl.y), 0, 0, cv::INTER_NEAREST);
  const cv::Rect target = cv::Rect(tl, scaled.size()) & cv::Rect(0, 0, impl_->image.cols, impl_->image.rows);
  if (target.area() > 0) scaled(target - tl).copyTo(impl_->image(target));
}

void PngCanvas::Rectangle(const Rect& rect, Color color, bool filled) {
  cv::rectangle(impl_->image, impl_->Px({rect.min_m.x(), rect.max_m.y()}), impl_->Px({rect.max_m.x(), rect.min_m.y()}),
                Bgr(color), filled ? cv::FILLED : 2);
}

void PngCanvas::Polygon(std::span<const Vec2> points, Color fill, Color outline) {
  std::vector<cv::Point> px;
  for (const Vec2& p : points) px.push_back(impl_->Px(p));
  cv::fillConvexPoly(impl_->image, px, Bgr(fill), cv::LINE_AA);
  cv::polylines(impl_->image, px, true, Bgr(outline), 1, cv::LINE_AA);
}

void PngCanvas::Line(const Vec2& a, const Vec2& b, Color color, double width_px) {
  cv::line(impl_->image, impl_->Px(a), impl_->Px(b), Bgr(color), std::max(1, int(std::lround(width_px))), cv::LINE_AA);
}

void PngCanvas::Text(const Vec2& at, const std::string& text, Color color) {
  // a black halo under the letters: a label reads over robots, crumbs and light walls alike
  cv::putText(impl_->image, text, impl_->Px(at), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(impl_->image, text, impl_->Px(at), cv::FONT_HERSHEY_SIMPLEX, 0.45, Bgr(color), 1, cv::LINE_AA);
}

int PngCanvas::width_px() const { return impl_->image.cols; }
int PngCanvas::height_px() const { return impl_->image.rows; }
const unsigned char* PngCanvas::bgr() const { return impl_->image.data; }

void PngCanvas::Save(const std::filesystem::path& path) const {
  WritePng(path, impl_->image.cols, impl_->image.rows, impl_->image.data, impl_->image.step);
}

void SaveScreenshot(const World& world, const DrawOptions& options, const std::filesystem::path& path,
                    double pixels_per_m) {
  PngCanvas canvas(world.def().grid.Bounds(), pixels_per_m);
  DrawWorld(world, canvas, options);
  canvas.Save(path);
}

void SaveScreenshot(const WorldDef& def, const Snapshot& snapshot, const DrawOptions& options,
                    const std::filesystem::path& path, double pixels_per_m) {
  PngCanvas canvas(def.grid.Bounds(), pixels_per_m);
  DrawSnapshot(def, snapshot, {}, canvas, options);
  canvas.Save(path);
}

struct VideoRecorder::Impl {
  std::unique_ptr<MjpegAviWriter> writer;
  Rect bounds;
  double scale;
};

VideoRecorder::VideoRecorder(const std::filesystem::path& path, const Rect& bounds, double fps, double pixels_per_m)
    : impl_(std::make_unique<Impl>()) {
  impl_->bounds = bounds;
  impl_->scale = pixels_per_m;
  PngCanvas probe(bounds, pixels_per_m);
  impl_->writer = std::make_unique<MjpegAviWriter>(path, probe.width_px(), probe.height_px(), fps);
}

VideoRecorder::~VideoRecorder() = default;

void VideoRecorder::AddFrame(const World& world, const DrawOptions& options) {
  PngCanvas canvas(impl_->bounds, impl_->scale);
  DrawWorld(world, canvas, options);
  Write(canvas);
}

void VideoRecorder::AddFrame(const WorldDef& def, const Snapshot& snapshot, const DrawOptions& options) {
  PngCanvas canvas(impl_->bounds, impl_->scale);
  DrawSnapshot(def, snapshot, {}, canvas, options);
  Write(canvas);
}

void VideoRecorder::Write(const PngCanvas& canvas) { impl_->writer->Write(canvas.bgr()); }

int VideoRecorder::frames() const { return impl_->writer->frames(); }

}  // namespace arena
