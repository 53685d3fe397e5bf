#pragma once
// The small drawing interface the core knows; arena::render implements it with OpenCV.
// Coordinates are world metres; the canvas maps them to pixels.
#include <cstdint>
#include <span>
#include <string>

#include "arena/core/map.h"

namespace arena {

class World;
struct WorldDef;
struct Snapshot;
struct SensorReading;

struct Color {
  uint8_t r, g, b;
};

class Canvas {
 public:
  virtual ~Canvas() = default;
  /// Paints the whole grid: occupied and free cells.
  virtual void Grid(const OccupancyGrid& grid, Color occupied, Color free) = 0;
  /// Outlines (or fills) an axis-aligned rectangle.
  virtual void Rectangle(const Rect& rect, Color color, bool filled) = 0;
  /// Fills a convex polygon and outlines it.
  virtual void Polygon(std::span<const Vec2> points, Color fill, Color outline) = 0;
  /// A straight line, width in pixels.
  virtual void Line(const Vec2& a, const Vec2& b, Color color, double width_px) = 0;
  /// A label whose lower-left corner is at `at`.
  virtual void Text(const Vec2& at, const std::string& text, Color color) = 0;
};

/// A crumb as drawn: where it was dropped and which way the robot was heading.
struct CrumbMark {
  Vec2 position_m;
  double heading_rad;
};

struct DrawOptions {
  bool sonar = false;                 ///< draw the sonar beams
  bool laser = false;                 ///< draw the laser beams (where fresh)
  std::span<const CrumbMark> crumbs;  ///< crumbs to draw as light dashes (paper, Figure 3)
  std::string caption;                ///< text in the top-left corner
};

/// Draws the map, zones, crumbs, robots with their heading, and optional beams.
void DrawWorld(const World& world, Canvas& canvas, const DrawOptions& options);

/// Draws a snapshot of a run of `def` as DrawWorld does, with its own crumbs (options.crumbs is
/// ignored); beams only where `readings` holds one reading per robot.
void DrawSnapshot(const WorldDef& def, const Snapshot& snapshot, std::span<const SensorReading> readings,
                  Canvas& canvas, const DrawOptions& options);

/// The name a picture gives a world: its file's stem ("maps/easy.yaml" gives "easy"), never a path.
std::string WorldName(const WorldDef& def);

/// The caption of a run's final picture: the world's name, the simulated time and the deliveries.
std::string FinalCaption(const World& world);
/// The same caption for a snapshot of a run of `def`.
std::string FinalCaption(const WorldDef& def, const Snapshot& snapshot);

}  // namespace arena
