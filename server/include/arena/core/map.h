#pragma once
// The occupancy grid every map format becomes, its loaders, and the derived data the
// simulator needs from it (merged collision rectangles, a clearance field for ray casting).
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "arena/core/geometry.h"

namespace arena {

/// A grid of square cells, row 0 at the bottom (y = origin), column 0 at the left.
/// Everything outside the grid counts as occupied.
struct OccupancyGrid {
  int width = 0;                 ///< cells along x
  int height = 0;                ///< cells along y
  double resolution_m = 0.1;     ///< side of one cell, metres
  Vec2 origin_m = Vec2::Zero();  ///< world position of the bottom-left corner of cell (0, 0)
  std::vector<uint8_t> cells;    ///< width * height, 1 = occupied, row-major from the bottom row

  bool InBounds(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width && cy < height; }
  bool Occupied(int cx, int cy) const { return !InBounds(cx, cy) || cells[size_t(cy) * width + cx] != 0; }
  /// Occupancy of the cell holding a world point (metres).
  bool OccupiedAt(const Vec2& p) const;
  Vec2 CellCenter(int cx, int cy) const { return origin_m + resolution_m * Vec2(cx + 0.5, cy + 0.5); }
  double width_m() const { return width * resolution_m; }
  double height_m() const { return height * resolution_m; }
  Rect Bounds() const { return {origin_m, origin_m + Vec2(width_m(), height_m())}; }
};

/// How a bitmap's grey levels become occupancy.
struct BitmapDef {
  std::filesystem::path image;    ///< PNG, PGM or BMP file
  double resolution_m = 0.1;      ///< metres per pixel
  Vec2 origin_m = Vec2::Zero();   ///< world position of the image's bottom-left corner
  bool negate = false;            ///< when true, white is occupied
  double occupied_thresh = 0.65;  ///< occupancy probability above which a pixel is occupied
  double free_thresh = 0.196;     ///< below which it is free; between the two: unknown = occupied
};

/// Largest accepted grid, in cells per side and in total (about 1 GiB of derived data).
inline constexpr int kMaxGridSide = 65536;
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
// Fuzz builds only (the libFuzzer convention): an input that declares a 2^28-cell image would
// cost seconds to allocate and decode under ASan. 2^18 keeps every check reachable and holds the
// bundled maps; tests/core checks the real limit.
inline constexpr int64_t kMaxGridCells = int64_t(1) << 18;
#else
inline constexpr int64_t kMaxGridCells = int64_t(1) << 28;
#endif

/// Throws LoadError naming the file unless it is a regular file ("<what> not found", "<what> is
/// not a regular file", or the system's reason it cannot be read).
void RequireRegularFile(const std::filesystem::path& path, const std::string& what);

/// Loads a bitmap (the top row of the image is +y); refuses anything but a regular file.
/// Throws LoadError naming the file.
OccupancyGrid LoadBitmap(const BitmapDef& def);

/// Loads a ROS map_server / nav2 map YAML (image, resolution, origin, negate,
/// occupied_thresh, free_thresh, mode). Throws LoadError naming the file and key.
OccupancyGrid LoadRosMap(const std::filesystem::path& yaml_path);

/// Builds a grid from text rows ('#' occupied, anything else free), the first row at the
/// top; throws LoadError (file "ascii map") when it has no cells or more than the limits.
OccupancyGrid GridFromAscii(std::string_view rows, double resolution_m, Vec2 origin_m = Vec2::Zero());

/// A block of cells [x0, x1) x [y0, y1).
struct CellRect {
  int x0, y0, x1, y1;
};

/// Covers the occupied cells exactly with disjoint rectangles: row runs merged upward.
std::vector<CellRect> MergeOccupiedCells(const OccupancyGrid& grid);

/// Distance (in cells, rounded down, saturating at 255) from the nearest point of each cell
/// to the nearest point of an occupied cell, counting the outside of the grid as occupied:
/// a ray from anywhere in the cell can travel that far without meeting an obstacle.
/// Occupied cells and their eight neighbours read 0.
std::vector<uint8_t> ClearanceField(const OccupancyGrid& grid);

}  // namespace arena
