#include "arena/core/ranger.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <numbers>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace arena {

namespace {

// atan2 to within 0.0015 rad, several times cheaper than std::atan2: the fan sweep only
// needs which beams a cell may cover, and widens the range by kFastAtan2Error
constexpr double kFastAtan2Error = 0.002;
double FastAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double a = std::min(ax, ay) / std::max(std::max(ax, ay), 1e-300);
  // atan(a) on [0, 1] (Rajan et al. 2006: max error 0.0015 rad)
  double r = std::numbers::pi / 4 * a + a * (1 - a) * (0.2447 + 0.0663 * a);
  if (ay > ax) r = std::numbers::pi / 2 - r;
  if (x < 0) r = std::numbers::pi - r;
  return y < 0 ? -r : r;
}

// jump through open space where the clearance is at least this many cells (measured: below
// it plain grid steps are cheaper than a jump); the field stores clearance + 1
constexpr int kMinJump = 4;
constexpr uint8_t kJumpFrom = kMinJump + 1;

}  // namespace

Ranger::Tiles Ranger::AllocateTiles(size_t bytes, uint8_t fill) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr size_t kHuge = size_t(2) << 20;
  if (bytes >= kHuge) {
    // pages of its own, 2 MiB aligned and advised onto transparent huge pages before their first
    // touch: heap memory that an earlier allocation touched stays on 4 KiB pages whatever the advice
    const size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
    void* mapped = mmap(nullptr, rounded + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapped == MAP_FAILED) throw std::bad_alloc();
    const uintptr_t begin = reinterpret_cast<uintptr_t>(mapped), start = (begin + kHuge - 1) & ~(kHuge - 1);
    if (start > begin) munmap(mapped, start - begin);
    munmap(reinterpret_cast<void*>(start + rounded), kHuge - (start - begin));
    auto* p = reinterpret_cast<uint8_t*>(start);
    madvise(p, rounded, MADV_HUGEPAGE);  // only advice: failure just means small pages
    std::memset(p, fill, bytes);
    return Tiles(p, TileDeleter{rounded});
  }
#endif
  // a cache line's alignment, so that a tile starts a line
  auto* p = static_cast<uint8_t*>(std::aligned_alloc(64, (bytes + 63) / 64 * 64));
  if (!p) throw std::bad_alloc();
  std::memset(p, fill, bytes);
  return Tiles(p);
}

void Ranger::TileDeleter::operator()(uint8_t* p) const {
#if defined(__linux__)
  if (mapped_bytes > 0) {
    munmap(p, mapped_bytes);
    return;
  }
#endif
  std::free(p);
}

Ranger::Ranger(const OccupancyGrid& grid, double robot_half_side_m)
    : grid_(grid),
      stride_(size_t(grid.width) + 2),
      tiles_x_((stride_ + kTileWidth - 1) / kTileWidth),
      half_side_m_(robot_half_side_m) {
  // of padded cell (x, y): 0 for occupied cells and the ring round the grid (the occupied
  // outside), clearance + 1 for free ones
  const std::vector<uint8_t> clearance = ClearanceField(grid);
  auto padded = [&](size_t x, size_t y) {
    if (x == 0 || y == 0 || x > size_t(grid.width) || y > size_t(grid.height) || grid.Occupied(int(x) - 1, int(y) - 1))
      return 0;
    return std::min(255, clearance[(y - 1) * grid.width + x - 1] + 1);
  };
  const size_t tiles_y = (size_t(grid.height) + 2 + kTileHeight - 1) / kTileHeight;
  padded_ = AllocateTiles(tiles_x_ * tiles_y * kTileWidth * kTileHeight / 2, 0);
  // the block level: each block's least clearance (0 where it holds an occupied cell)
  coarse_tiles_x_ = ((stride_ + kBlock - 1) / kBlock + kTile - 1) / kTile;
  const size_t coarse_tiles_y = ((size_t(grid.height) + 2 + kBlock - 1) / kBlock + kTile - 1) / kTile;
  coarse_ = AllocateTiles(coarse_tiles_x_ * coarse_tiles_y * kTile * kTile, 255);
  for (size_t y = 0; y < size_t(grid.height) + 2; ++y)
    for (size_t x = 0; x < stride_; ++x) {
      const int v = padded(x, y);
      padded_[FieldByte(x, y)] |= uint8_t(std::min(v, kFieldMax) << FieldShift(x));
      uint8_t& block = coarse_[BlockIndex(x, y)];
      block = std::min<uint8_t>(block, std::max(1, v) - 1);
    }
  // boundary cells, counting-sorted into buckets (the ring outside the grid included)
  ebw_ = std::max(1, int(std::ceil(grid.width_m() / edge_bucket_m_)) + 2);
  ebh_ = std::max(1, int(std::ceil(grid.height_m() / edge_bucket_m_)) + 2);
  std::vector<std::pair<int, EdgeCell>> edges;
  for (int y = -1; y <= grid.height; ++y)
    for (int x = -1; x <= grid.width; ++x) {
      if (!grid.Occupied(x, y)) continue;
      auto open = [&](int nx, int ny) { return grid.InBounds(nx, ny) && !grid.Occupied(nx, ny); };
      const uint8_t faces = uint8_t((open(x - 1, y) ? kOpenLeft : 0) | (open(x + 1, y) ? kOpenRight : 0) |
                                    (open(x, y - 1) ? kOpenDown : 0) | (open(x, y + 1) ? kOpenUp : 0));
      if (faces == 0) continue;
      const int bx = std::clamp(int(std::floor(x * grid.resolution_m / edge_bucket_m_)) + 1, 0, ebw_ - 1);
      const int by = std::clamp(int(std::floor(y * grid.resolution_m / edge_bucket_m_)) + 1, 0, ebh_ - 1);
      edges.push_back({by * ebw_ + bx, {x, y, faces}});
    }
  edge_start_.assign(size_t(ebw_) * ebh_ + 1, 0);
  for (const auto& e : edges) ++edge_start_[e.first + 1];
  for (size_t b = 1; b < edge_start_.size(); ++b) edge_start_[b] += edge_start_[b - 1];
  edge_cells_.resize(edges.size());
  std::vector<int> fill(edge_start_.begin(), edge_start_.end() - 1);
  for (const auto& e : edges) edge_cells_[fill[e.first]++] = e.second;

  bw_ = std::max(1, int(std::ceil(grid.width_m() / kBucket_m)));
  bh_ = std::max(1, int(std::ceil(grid.height_m() / kBucket_m)));
  std::vector<std::pair<uint64_t, int>> keyed(size_t(bw_) * bh_);
  for (int by = 0; by < bh_; ++by)
    for (int bx = 0; bx < bw_; ++bx)
      keyed[size_t(by) * bw_ + bx] = {MortonKey(uint32_t(bx), uint32_t(by)), by * bw_ + bx};
  std::ranges::sort(keyed);
  z_rank_.resize(keyed.size());
  for (size_t rank = 0; rank < keyed.size(); ++rank) z_rank_[keyed[rank].second] = int(rank);
}

double Ranger::CastGrid(const Vec2& origin, const Vec2& dir, double max_m) const {
  double range;
  CastGrid(origin, {&dir, 1}, max_m, {&range, 1});
  return range;
}

void Ranger::CastGrid(const Vec2& origin, std::span<const Vec2> dirs, double max_m, std::span<double> out) const {
  // work in padded cell units: ray k is p(t) = start + t * dirs[k], t in cells; the field has
  // a ring of zero clearance (occupied) round the grid, so no bounds checks are needed
  const double res = grid_.resolution_m;
  const Vec2 start = (origin - grid_.origin_m) / res + Vec2(1, 1);
  const double tmax = max_m / res;
  if (!(start.x() >= 1 && start.y() >= 1 && start.x() < grid_.width + 1 && start.y() < grid_.height + 1) ||
      Field(size_t(start.x()), size_t(start.y())) == 0) {
    std::fill(out.begin(), out.end(), 0.0);
    return;
  }
  // the first jump is the same for every beam: the origin's clearance
  const size_t ox = size_t(start.x()), oy = size_t(start.y());
  const int origin_block = coarse_[BlockIndex(ox, oy)];
  const int origin_jump = origin_block >= kMinJump ? origin_block : Field(ox, oy) - 1;
  const double t0 = origin_jump >= kMinJump ? std::min(origin_jump - 1e-9, tmax) : 0.0;
  // every beam's first read after the common jump, requested at once: the reads of one beam
  // depend on each other, but those of different beams can be in flight together
  if (t0 > 0)
    for (const Vec2& d : dirs) PrefetchCell(size_t(start.x() + t0 * d.x()), size_t(start.y() + t0 * d.y()));
  for (size_t k = 0; k < dirs.size(); ++k) {
    const double dx = dirs[k].x(), dy = dirs[k].y();
    const ptrdiff_t sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
    const double inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;  // +-inf for an axis-parallel ray
    const double dtx = std::abs(inv_dx), dty = std::abs(inv_dy);
    const double next_x = dx > 0 ? 1.0 : 0.0, next_y = dy > 0 ? 1.0 : 0.0;  // boundary ahead, from the cell corner
    double t = t0;
    out[k] = max_m;
    if (t >= tmax) continue;
    size_t cx = size_t(start.x() + t * dx), cy = size_t(start.y() + t * dy);
    while (true) {
      // every point of a block (or cell) is at least its clearance from any obstacle: jump
      // that far; the block level first, as it is small enough to stay in cache
      const int block = coarse_[BlockIndex(cx, cy)];
      const int jump = block >= kMinJump ? block : Field(cx, cy) - 1;
      if (jump >= kMinJump) {
        t += jump - 1e-9;
        if (t >= tmax) break;
        cx = size_t(start.x() + t * dx);
        cy = size_t(start.y() + t * dy);
        continue;
      }
      // grid steps (Amanatides and Woo) to whichever cell boundary comes first, until the
      // ray hits, leaves the range, or reaches open space again
      double tx = dx != 0 ? (double(cx) + next_x - start.x()) * inv_dx : INFINITY;
      double ty = dy != 0 ? (double(cy) + next_y - start.y()) * inv_dy : INFINITY;
      uint8_t v;
      do {
        const bool along_x = tx < ty;
        t = std::max(t, along_x ? tx : ty);
        tx += along_x ? dtx : 0.0;
        ty += along_x ? 0.0 : dty;
        cx += along_x ? sx : 0;
        cy += along_x ? 0 : sy;
        v = uint8_t(Field(cx, cy));
      } while (t < tmax && v != 0 && v < kJumpFrom);
      if (t >= tmax) break;
      if (v == 0) {
        out[k] = t * res;
        break;
      }
    }
  }
}

bool Ranger::PaddedCell(const Vec2& p, size_t& x, size_t& y) const {
  const Vec2 c = (p - grid_.origin_m) / grid_.resolution_m + Vec2(1, 1);
  if (!(c.x() >= 1 && c.y() >= 1 && c.x() < grid_.width + 1 && c.y() < grid_.height + 1)) return false;
  x = size_t(c.x());
  y = size_t(c.y());
  return true;
}

void Ranger::Prefetch(const Vec2& p) const {
  if (size_t x, y; PaddedCell(p, x, y)) PrefetchCell(x, y);
}

void Ranger::PrefetchCell(size_t x, size_t y) const {
  __builtin_prefetch(&coarse_[BlockIndex(x, y)]);
  __builtin_prefetch(&padded_[FieldByte(x, y)]);
}

void Ranger::CastFan(const Vec2& origin, double heading_rad, double first_rad, double step_rad, int count, double max_m,
                     float* out, std::span<const int> targets) const {
  std::fill(out, out + count, float(max_m));
  if (grid_.OccupiedAt(origin)) {
    std::fill(out, out + count, 0.0f);
    return;
  }
  // per beam: its direction and inverse, for the slab test against axis-aligned cells; the
  // fan's unit vectors are computed once and rotated by the heading
  thread_local std::vector<std::array<double, 4>> beams;
  thread_local std::vector<Vec2> fan_dirs;
  thread_local std::array<double, 3> fan_key = {0, 0, -1};
  if (fan_key != std::array<double, 3>{first_rad, step_rad, double(count)}) {
    fan_dirs.resize(size_t(count));
    for (int b = 0; b < count; ++b) fan_dirs[b] = Heading(first_rad + b * step_rad);
    fan_key = {first_rad, step_rad, double(count)};
  }
  beams.resize(size_t(count));
  const double ch = std::cos(heading_rad), sh = std::sin(heading_rad);
  for (int b = 0; b < count; ++b) {
    const double dx = ch * fan_dirs[b].x() - sh * fan_dirs[b].y(), dy = sh * fan_dirs[b].x() + ch * fan_dirs[b].y();
    beams[b] = {dx, dy, 1.0 / dx, 1.0 / dy};
  }
  const double pi = std::numbers::pi;
  // the beams that may pass within `radius` of the point `rel` (relative to the origin),
  // [lo, hi]; empty when lo > hi; the whole fan when the circle is near the origin or the
  // range wraps round
  const double middle = 0.5 * (count - 1) * step_rad;  // of the fan, from its first beam
  const double middle_bearing = WrapAngle(heading_rad + first_rad + middle);
  const double inv_step = 1.0 / step_rad;
  auto beams_near = [&](double rx, double ry, double d, double radius, int& lo, int& hi) {
    lo = 0;
    hi = count - 1;
    if (d <= 2 * radius) return;
    // the circle's bearing from the fan's middle, in (-pi, pi]
    double centre = FastAtan2(ry, rx) - middle_bearing;
    if (centre > pi) centre -= 2 * pi;
    if (centre <= -pi) centre += 2 * pi;
    const double half = radius / (d - radius) + kFastAtan2Error;  // >= asin(radius / d)
    if (centre - half < -pi || centre + half > pi) return;
    // first and last beam index within, by truncation (std::ceil and std::floor are slow
    // without SSE4.1); both bounds lie within [-2 count, 2 count]
    const double first = (centre + middle - half) * inv_step, last = (centre + middle + half) * inv_step;
    if (first > 0) lo = int(first) + (double(int(first)) < first);
    hi = last < 0 ? -1 : std::min(count - 1, int(last));
  };
  const double res = grid_.resolution_m;
  const double circum = res * std::numbers::sqrt2 / 2;
  const double reach = max_m + 2 * circum;
  const double bucket_circum = edge_bucket_m_ * std::numbers::sqrt2 / 2 + 2 * circum;  // its cells may overhang it
  // buckets ring by ring outward from the origin's, so near walls shorten the beams early;
  // a bucket outside the fan, or behind what the beams through it already hit, is skipped
  // whole (for the laser that is the half circle behind the robot and most far buckets)
  const int obx = int(std::floor((origin.x() - grid_.origin_m.x()) / edge_bucket_m_)) + 1;
  const int oby = int(std::floor((origin.y() - grid_.origin_m.y()) / edge_bucket_m_)) + 1;
  const int rings = int(std::ceil(reach / edge_bucket_m_));
  auto visit = [&](int bx, int by) {
    if (bx < 0 || by < 0 || bx >= ebw_ || by >= ebh_) return;
    const size_t bucket = size_t(by) * ebw_ + bx;
    if (edge_start_[bucket] == edge_start_[bucket + 1]) return;
    {
      // bucket bx covers cells from x = (bx - 1) * edge_bucket_m_ on (the ring outside the grid is bucket 0)
      const double rx = grid_.origin_m.x() + (bx - 0.5) * edge_bucket_m_ - origin.x();
      const double ry = grid_.origin_m.y() + (by - 0.5) * edge_bucket_m_ - origin.y();
      const double d = std::sqrt(rx * rx + ry * ry);  // std::hypot guards against overflow, at 5x the cost
      int lo, hi;
      beams_near(rx, ry, d, bucket_circum, lo, hi);
      const double nearest = d - bucket_circum;
      if (std::all_of(out + lo, out + hi + 1, [&](float range) { return range <= nearest; })) return;  // lo > hi too
    }
    for (int k = edge_start_[bucket]; k < edge_start_[bucket + 1]; ++k) {
      const EdgeCell& e = edge_cells_[k];
      const double x0 = grid_.origin_m.x() + res * e.x - origin.x();
      const double y0 = grid_.origin_m.y() + res * e.y - origin.y();
      const double x1 = x0 + res, y1 = y0 + res;
      // a ray from free space first enters an occupied cell through a face it shares with a
      // free cell, and only a face the origin lies in front of: a cell with no such face is
      // never the first hit (a beam reaches it through a nearer occupied cell)
      const bool faces_origin = ((e.faces & kOpenLeft) && x0 >= 0) || ((e.faces & kOpenRight) && x1 <= 0) ||
                                ((e.faces & kOpenDown) && y0 >= 0) || ((e.faces & kOpenUp) && y1 <= 0);
      if (!faces_origin) continue;
      const double cx = x0 + 0.5 * res, cy = y0 + 0.5 * res;
      const double d2 = cx * cx + cy * cy;
      if (d2 > reach * reach) continue;
      const double d = std::sqrt(d2);
      const double nearest = d - circum;
      // beams within the cell's angular extent (its circumcircle seen from the origin)
      int lo, hi;
      beams_near(cx, cy, d, circum, lo, hi);
      for (int b = lo; b <= hi; ++b) {
        if (out[b] <= nearest) continue;  // something nearer already blocks this beam
        const auto& [dx, dy, ix, iy] = beams[b];
        // slab test of the ray (origin, dir) against [x0, x1] x [y0, y1]
        double ta = x0 * ix, tb = x1 * ix;
        if (ta > tb) std::swap(ta, tb);
        double tc = y0 * iy, td = y1 * iy;
        if (tc > td) std::swap(tc, td);
        const double enter = std::max(ta, tc), leave = std::min(tb, td);
        if (enter <= leave && leave >= 0 && enter < out[b]) out[b] = float(std::max(0.0, enter));  // NaN fails
      }
    }
  };
  for (int ring = 0; ring <= rings; ++ring) {
    if (ring == 0) {
      visit(obx, oby);
      continue;
    }
    for (int i = -ring; i <= ring; ++i) {
      visit(obx + i, oby - ring);
      visit(obx + i, oby + ring);
    }
    for (int i = -ring + 1; i <= ring - 1; ++i) {
      visit(obx - ring, oby + i);
      visit(obx + ring, oby + i);
    }
  }
  // robots: only the beams that pass near each one
  const double bound = half_side_m_ * std::numbers::sqrt2;
  for (const int i : targets) {
    const RangeTarget& target = targets_[i];
    const Vec2 rel = target.center_m - origin;
    const double d = rel.norm();
    int lo, hi;
    beams_near(rel.x(), rel.y(), d, bound, lo, hi);
    for (int b = lo; b <= hi; ++b) {
      if (out[b] <= d - bound) continue;
      const Vec2 dir(beams[b][0], beams[b][1]);
      out[b] = float(std::min<double>(
          out[b], RayHitsSquare(origin, dir, target.center_m, target.cos_a, target.sin_a, half_side_m_)));
    }
  }
}

void Ranger::SetTargets(std::span<const RangeTarget> targets) {
  targets_.assign(targets.begin(), targets.end());
  start_.assign(size_t(bw_) * bh_ + 1, 0);
  auto bucket_of = [&](const Vec2& p) {
    return BucketIndex(p.y() - grid_.origin_m.y(), bh_) * bw_ + BucketIndex(p.x() - grid_.origin_m.x(), bw_);
  };
  // counting sort of the targets by bucket
  bucket_.resize(targets_.size());
  for (size_t i = 0; i < targets_.size(); ++i) ++start_[(bucket_[i] = bucket_of(targets_[i].center_m)) + 1];
  for (size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
  order_.resize(targets_.size());
  fill_.assign(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < targets_.size(); ++i) order_[fill_[bucket_[i]]++] = int(i);
  bucketed_.resize(targets_.size());
  for (size_t k = 0; k < order_.size(); ++k) bucketed_[k] = targets_[order_[k]];
  // the same buckets visited in Z-order
  visit_.resize(targets_.size());
  occupied_.clear();
  for (size_t k = 0; k < order_.size(); k = size_t(start_[occupied_.back() + 1]))
    occupied_.push_back(bucket_[order_[k]]);
  const size_t m = occupied_.size();
  if (m * std::bit_width(m) < z_rank_.size()) {
    // few robots on a large map: sort the occupied buckets by rank, rather than pass over every bucket
    std::ranges::sort(occupied_, {}, [&](int b) { return z_rank_[b]; });
    auto next = visit_.begin();
    for (int b : occupied_) next = std::copy(order_.begin() + start_[b], order_.begin() + start_[b + 1], next);
    return;
  }
  // a counting sort by each bucket's rank
  fill_.assign(z_rank_.size() + 1, 0);
  for (int b : occupied_) fill_[z_rank_[b] + 1] = start_[b + 1] - start_[b];
  for (size_t r = 1; r < fill_.size(); ++r) fill_[r] += fill_[r - 1];
  for (int b : occupied_)
    std::copy(order_.begin() + start_[b], order_.begin() + start_[b + 1], visit_.begin() + fill_[z_rank_[b]]);
}

int Ranger::BucketIndex(double offset_m, int count) const {
  // truncation for floor (a library call without SSE4.1): below 0 both clamp to bucket 0
  return int(std::clamp(offset_m * (1.0 / kBucket_m), 0.0, double(count - 1)));
}

Ranger::BucketSpan Ranger::BucketsWithin(const Vec2& p, double reach) const {
  const Vec2 offset = p - grid_.origin_m;
  return {BucketIndex(offset.x() - reach, bw_), BucketIndex(offset.x() + reach, bw_),
          BucketIndex(offset.y() - reach, bh_), BucketIndex(offset.y() + reach, bh_)};
}

double Ranger::WallClearance(const Vec2& p) const {
  size_t x, y;
  if (!PaddedCell(p, x, y)) return 0.0;
  const int v = Field(x, y);
  // a capped cell is at least kFieldMax - 1 cells clear, and at least its block's clearance
  return (v < kFieldMax ? std::max(0, v - 1) : std::max(kFieldMax - 1, int(coarse_[BlockIndex(x, y)]))) *
         grid_.resolution_m;
}

bool Ranger::WallWithin(const Vec2& p, double distance_m) const {
  const double res = grid_.resolution_m;
  const Vec2 c = (p - grid_.origin_m) / res;  // in cells
  if (!(c.x() >= 0 && c.y() >= 0 && c.x() < grid_.width && c.y() < grid_.height)) return true;
  if (WallClearance(p) > distance_m) return false;
  // row by row, the cells whose squares come within `reach` cells of c (p's own cell among
  // them); the padded field's ring of zeros stands for the whole outside, as nothing beyond it
  // is nearer
  const double reach = distance_m / res + 1e-9;
  const int y0 = std::max(-1, int(std::floor(c.y() - reach))), y1 = std::min(grid_.height, int(c.y() + reach));
  for (int y = y0; y <= y1; ++y) {
    const double dy = y > c.y() ? y - c.y() : std::max(0.0, c.y() - (y + 1));
    const double half = std::sqrt(std::max(0.0, reach * reach - dy * dy));
    const int x0 = std::max(-1, int(std::floor(c.x() - half))), x1 = std::min(grid_.width, int(c.x() + half));
    for (int x = x0; x <= x1; ++x)
      if (Field(size_t(x + 1), size_t(y + 1)) == 0) return true;
  }
  return false;
}

bool Ranger::TargetWithin(const Vec2& p, double distance_m, int self) const {
  if (targets_.empty()) return false;
  const BucketSpan span = BucketsWithin(p, distance_m);
  for (int by = span.y0; by <= span.y1; ++by)
    for (int k = start_[by * bw_ + span.x0]; k < start_[by * bw_ + span.x1 + 1]; ++k)
      if (order_[k] != self && (bucketed_[k].center_m - p).squaredNorm() < distance_m * distance_m) return true;
  return false;
}

void Ranger::Nearby(const Vec2& p, double radius_m, int self, std::vector<int>& out) const {
  out.clear();
  if (targets_.empty()) return;
  const double reach = radius_m + half_side_m_ * std::numbers::sqrt2;
  const BucketSpan span = BucketsWithin(p, reach);
  for (int by = span.y0; by <= span.y1; ++by)
    for (int k = start_[by * bw_ + span.x0]; k < start_[by * bw_ + span.x1 + 1]; ++k)
      if (order_[k] != self && (bucketed_[k].center_m - p).squaredNorm() <= reach * reach) out.push_back(order_[k]);
}

void Ranger::CastTargets(const Vec2& origin, std::span<const Vec2> dirs, int self, std::span<double> range) const {
  if (targets_.empty()) return;
  const double bound = half_side_m_ * std::numbers::sqrt2;
  const double reach = *std::ranges::max_element(range) + bound;
  const BucketSpan span = BucketsWithin(origin, reach);
  // the targets within reach, gathered without a branch per target (which are near is
  // unpredictable), then tested beam by beam
  thread_local std::vector<int> near;
  near.resize(targets_.size());
  size_t count = 0;
  for (int by = span.y0; by <= span.y1; ++by)
    for (int k = start_[by * bw_ + span.x0]; k < start_[by * bw_ + span.x1 + 1]; ++k) {
      near[count] = k;
      count += ((bucketed_[k].center_m - origin).squaredNorm() <= reach * reach) & (order_[k] != self);
    }
  for (size_t n = 0; n < count; ++n) {
    const RangeTarget& t = bucketed_[near[n]];
    const Vec2 rel = t.center_m - origin;
    for (size_t b = 0; b < dirs.size(); ++b) {
      // cheap reject with the square's bounding circle
      const Vec2& dir = dirs[b];
      const double along = rel.dot(dir);
      const double across = rel.x() * dir.y() - rel.y() * dir.x();
      if (std::abs(across) > bound || along < -bound || along - bound > range[b]) continue;
      range[b] = std::min(range[b], RayHitsSquare(origin, dir, t.center_m, t.cos_a, t.sin_a, half_side_m_));
    }
  }
}

}  // namespace arena
