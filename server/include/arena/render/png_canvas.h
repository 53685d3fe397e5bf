#pragma once
// The core's Canvas on OpenCV's drawing: pictures (PNG, by zlib) and videos (MJPG, by stb) of a world.
#include <filesystem>
#include <memory>

#include "arena/core/canvas.h"

namespace arena {

/// A raster canvas of a world region at a fixed scale; the only place that includes OpenCV.
class PngCanvas : public Canvas {
 public:
  /// A canvas covering `bounds` at `pixels_per_m`.
  PngCanvas(const Rect& bounds, double pixels_per_m);
  ~PngCanvas() override;

  void Grid(const OccupancyGrid& grid, Color occupied, Color free) override;
  void Rectangle(const Rect& rect, Color color, bool filled) override;
  void Polygon(std::span<const Vec2> points, Color fill, Color outline) override;
  void Line(const Vec2& a, const Vec2& b, Color color, double width_px) override;
  void Text(const Vec2& at, const std::string& text, Color color) override;

  int width_px() const;
  int height_px() const;
  /// Writes the picture as PNG; throws std::runtime_error naming the file on failure.
  void Save(const std::filesystem::path& path) const;
  /// The pixels as 8-bit BGR rows (OpenCV's order), width_px() * height_px() * 3 bytes.
  const unsigned char* bgr() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Default scale of screenshots: 20 pixels per metre (667 px for the paper's 33.33 m).
inline constexpr double kDefaultPixelsPerMetre = 20.0;

/// Draws the world and writes it as a PNG.
void SaveScreenshot(const World& world, const DrawOptions& options, const std::filesystem::path& path,
                    double pixels_per_m = kDefaultPixelsPerMetre);

/// Draws a snapshot of a run of `def` (a recorded tick) and writes it as a PNG.
void SaveScreenshot(const WorldDef& def, const Snapshot& snapshot, const DrawOptions& options,
                    const std::filesystem::path& path, double pixels_per_m = kDefaultPixelsPerMetre);

/// Records frames of a run into an MJPG video (AVI container).
class VideoRecorder {
 public:
  /// Opens the file; throws std::runtime_error naming it when no writer can be opened.
  VideoRecorder(const std::filesystem::path& path, const Rect& bounds, double fps,
                double pixels_per_m = kDefaultPixelsPerMetre / 2);
  ~VideoRecorder();
  void AddFrame(const World& world, const DrawOptions& options);
  /// A frame of a snapshot of a run of `def`.
  void AddFrame(const WorldDef& def, const Snapshot& snapshot, const DrawOptions& options);
  int frames() const;

 private:
  void Write(const PngCanvas& canvas);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arena
