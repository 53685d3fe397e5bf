#pragma once
// Range sensing: rays traced through the occupancy grid, skipping open space with a
// clearance field (never past an occupied cell), and exact ray/square tests against robots
// found through a bucket grid.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "arena/core/map.h"

namespace arena {

/// A robot as range sensors see it: an oriented square.
struct RangeTarget {
  Vec2 center_m;
  double cos_a, sin_a;
};

class Ranger {
 public:
  /// Keeps a reference to `grid` (which must outlive the Ranger) and derives its clearance field.
  Ranger(const OccupancyGrid& grid, double robot_half_side_m);

  /// Distance from `origin` along unit `dir` to the first occupied cell, capped at max_m.
  double CastGrid(const Vec2& origin, const Vec2& dir, double max_m) const;

  /// The same for several unit directions from one origin, out[k] for dirs[k].
  void CastGrid(const Vec2& origin, std::span<const Vec2> dirs, double max_m, std::span<double> out) const;

  /// A fan of `count` beams from `origin`, beam b at heading + first_rad + b * step_rad,
  /// each the distance to the first occupied cell or (of `targets`, indices into the last
  /// SetTargets' targets, as Nearby gives them) robot, capped at max_m, written to out[0..count). Exact like CastGrid,
  /// but by sweeping the obstacle boundary cells within range once for the whole fan instead of tracing each beam: for
  /// the 361-beam laser several times faster.
  void CastFan(const Vec2& origin, double heading_rad, double first_rad, double step_rad, int count, double max_m,
               float* out, std::span<const int> targets = {}) const;

  /// Asks for the clearance of p's cell (and its block) to be brought into cache, without waiting:
  /// the first read of a cast from p.
  void Prefetch(const Vec2& p) const;

  /// Rebuilds the robot buckets from the current robot squares (once per sensing pass).
  void SetTargets(std::span<const RangeTarget> targets);

  /// A lower bound on the distance from `p` to the nearest occupied cell or the outside of the
  /// grid, metres (0 in an occupied cell): every point of p's cell is at least that far from both.
  /// Within two cells' diagonals of the distance up to 14 cells (1.4 m on 0.1 m cells); beyond,
  /// at least 14 cells and the least clearance of p's 4 x 4 block.
  double WallClearance(const Vec2& p) const;

  /// Whether an occupied cell or the outside of the grid lies within `distance_m` of `p` (exact:
  /// the clearance first, then the cells within reach row by row where it cannot tell).
  bool WallWithin(const Vec2& p, double distance_m) const;

  /// Whether any target but `self`, of the last SetTargets, has its centre within `distance_m` of `p`.
  bool TargetWithin(const Vec2& p, double distance_m, int self) const;

  /// Indices of targets whose squares may lie within `radius_m` of `p`, except `self`.
  void Nearby(const Vec2& p, double radius_m, int self, std::vector<int>& out) const;

  /// Shortens each range[k] (of the beam from `origin` along unit dirs[k]) to the distance to
  /// the nearest target square that beam hits within it, of all targets except `self`.
  void CastTargets(const Vec2& origin, std::span<const Vec2> dirs, int self, std::span<double> range) const;

  /// The targets of the last SetTargets, bucket by bucket, the buckets in Z-order (the Morton
  /// order of their coordinates): visiting robots in this order keeps the map they read in cache.
  std::span<const int> TargetsInBucketOrder() const { return visit_; }

  const OccupancyGrid& grid() const { return grid_; }

 private:
  const OccupancyGrid& grid_;
  // the field's and the block level's memory: when large, pages of its own from the OS
  struct TileDeleter {
    size_t mapped_bytes;  // 0 (as std::unique_ptr value-initializes it): from the heap
    void operator()(uint8_t* p) const;
  };
  using Tiles = std::unique_ptr<uint8_t[], TileDeleter>;
  static Tiles AllocateTiles(size_t bytes, uint8_t fill);
  size_t stride_;  // padded row length
  // clearance + 1 in cells (0 = occupied), one-cell ring of zeros, 4 bits a cell (half the
  // bytes to miss the cache), capped at kFieldMax. Exact where it is read as a jump: a cast
  // does so only in a 4 x 4 block of least clearance below 4, where no cell's exceeds 3 + 5
  // (cells 3 sqrt 2 apart); elsewhere it only tells 0 and below 5 from more. On huge pages
  // where the OS offers them (rays read it all over a large map: with 4 KiB pages most reads
  // miss the TLB). In tiles of kTileWidth x kTileHeight cells, one cache line each, tiles_x_ to
  // a row of tiles: a ray's steps near a wall stay within a line or two, where row by row each
  // step up or down is a new line
  static constexpr int kFieldMax = 15;
  static constexpr size_t kTileWidth = 16, kTileHeight = 8;
  size_t tiles_x_;
  Tiles padded_;
  // entry (x, y)'s place in tiles of W x H entries, tiles_x to a row of tiles
  template <size_t W, size_t H>
  static size_t TiledIndex(size_t x, size_t y, size_t tiles_x) {
    return ((y / H) * tiles_x + x / W) * (W * H) + (y % H) * W + x % W;
  }
  size_t FieldByte(size_t x, size_t y) const { return TiledIndex<kTileWidth, kTileHeight>(x, y, tiles_x_) / 2; }
  static int FieldShift(size_t x) { return int(x & 1) * 4; }
  int Field(size_t x, size_t y) const { return (padded_[FieldByte(x, y)] >> FieldShift(x)) & 15; }
  // the least clearance of each kBlock x kBlock block of the padded field, a byte each: an
  // eighth the size of the field (about 350 KiB on a 1,000-robot map), so open-space jumps hit cache
  // (in tiles of kTile x kTile blocks, one cache line each; allocated like the field, so that a
  // tile starts a line)
  static constexpr size_t kBlock = 4, kTile = 8;
  size_t coarse_tiles_x_ = 0;
  Tiles coarse_;
  size_t BlockIndex(size_t x, size_t y) const {
    return TiledIndex<kTile, kTile>(x / kBlock, y / kBlock, coarse_tiles_x_);
  }
  double half_side_m_;
  // occupied cells with a free 4-neighbour (and the ring just outside the grid): the only
  // cells a ray from free space can enter first; bucketed by edge_bucket_m_ squares
  double edge_bucket_m_ = 1.0;
  int ebw_ = 0, ebh_ = 0;
  std::vector<int> edge_start_;
  // a boundary cell: its coordinates and which of its 4 neighbours are free (kOpen* bits)
  struct EdgeCell {
    int32_t x, y;
    uint8_t faces;
  };
  static constexpr uint8_t kOpenLeft = 1, kOpenRight = 2, kOpenDown = 4, kOpenUp = 8;
  std::vector<EdgeCell> edge_cells_;
  // robot buckets in counting-sort layout: bucket b holds order_[start_[b] .. start_[b+1]);
  // a little over the sonar's reach (5 m plus a robot's circumradius), so that a sonar query
  // visits at most 3 x 3 buckets
  static constexpr double kBucket_m = 5.5;
  int bw_ = 0, bh_ = 0;
  std::vector<int> start_, order_;
  std::vector<int> bucket_, fill_;  // SetTargets' scratch: each target's bucket, the next free slots
  std::vector<int> z_rank_;         // each bucket's place in Z-order
  std::vector<int> occupied_;       // SetTargets' scratch: the buckets holding targets
  std::vector<int> visit_;          // the targets bucket by bucket in Z-order
  std::vector<RangeTarget> targets_;
  std::vector<RangeTarget> bucketed_;  // targets_[order_[k]] at k: a query reads whole rows of buckets in sequence

  // the rows [y0, y1] and columns [x0, x1] of robot buckets within `reach` of p
  struct BucketSpan {
    int x0, x1, y0, y1;
  };
  BucketSpan BucketsWithin(const Vec2& p, double reach) const;
  // the robot bucket (of `count` along an axis) holding a point `offset_m` from the grid's origin
  int BucketIndex(double offset_m, int count) const;
  // the padded field's cell (x, y) holding p; false outside the grid
  bool PaddedCell(const Vec2& p, size_t& x, size_t& y) const;
  // starts loading the clearance of padded cell (x, y) and of its block
  void PrefetchCell(size_t x, size_t y) const;
};

}  // namespace arena
