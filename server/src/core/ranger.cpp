#include "arena/core/ranger.h"

#include <algorithm>
#include <cmath>

namespace arena {

namespace {
// jump through open space from this encoded clearance on (tuned by /tmp-free micro-benchmark:
// below it a plain grid step is cheaper than a jump)
constexpr uint8_t kJumpFrom = 5;
}  // namespace

Ranger::Ranger(const OccupancyGrid& grid, double robot_half_side_m)
    : grid_(grid), stride_(size_t(grid.width) + 2), half_side_m_(robot_half_side_m) {
  // 0 for occupied cells, clearance + 1 for free ones, with a ring of zeros (the occupied
  // outside) round the grid
  const std::vector<uint8_t> clearance = ClearanceField(grid);
  padded_.assign(stride_ * (size_t(grid.height) + 2), 0);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x)
      if (!grid.Occupied(x, y))
        padded_[size_t(y + 1) * stride_ + x + 1] = uint8_t(std::min(255, clearance[size_t(y) * grid.width + x] + 1));
  bw_ = std::max(1, int(std::ceil(grid.width_m() / bucket_m_)));
  bh_ = std::max(1, int(std::ceil(grid.height_m() / bucket_m_)));
}

double Ranger::CastGrid(const Vec2& origin, const Vec2& dir, double max_m) const {
  // work in cell units: the ray is p(t) = start + t * dir, t in cells; the padded field
  // has a ring of zero clearance (occupied) round the grid, so no bounds checks are needed
  const double res = grid_.resolution_m;
  const Vec2 start = (origin - grid_.origin_m) / res;
  const double dx = dir.x(), dy = dir.y();
  const double tmax = max_m / res;
  int cx = int(std::floor(start.x())), cy = int(std::floor(start.y()));
  if (grid_.Occupied(cx, cy)) return 0.0;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const ptrdiff_t step_x = sx, step_y = sy * ptrdiff_t(stride_);
  const double inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;  // +-inf for an axis-parallel ray
  const double dtx = std::abs(inv_dx), dty = std::abs(inv_dy);
  double t = 0.0;
  while (true) {
    const uint8_t* cell = &padded_[size_t(cy + 1) * stride_ + cx + 1];
    if (*cell >= kJumpFrom) {
      // every point of this cell is at least *cell - 1 cells from any obstacle: jump that far
      t += *cell - 1 - 1e-9;
      if (t >= tmax) return max_m;
      cx = int(std::floor(start.x() + t * dx));
      cy = int(std::floor(start.y() + t * dy));
      continue;
    }
    // grid steps (Amanatides and Woo) to whichever cell boundary comes first, until the
    // ray hits, leaves the range, or reaches open space again
    const double x = start.x() + t * dx, y = start.y() + t * dy;
    double tx = dx != 0 ? t + ((sx > 0 ? cx + 1 : cx) - x) * inv_dx : INFINITY;
    double ty = dy != 0 ? t + ((sy > 0 ? cy + 1 : cy) - y) * inv_dy : INFINITY;
    while (true) {
      if (tx < ty) {
        t = std::max(t, tx);
        tx += dtx;
        cx += sx;
        cell += step_x;
      } else {
        t = std::max(t, ty);
        ty += dty;
        cy += sy;
        cell += step_y;
      }
      if (t >= tmax) return max_m;
      if (*cell == 0) return t * res;
      if (*cell >= kJumpFrom) break;
    }
  }
}

void Ranger::SetTargets(std::span<const RangeTarget> targets) {
  targets_.assign(targets.begin(), targets.end());
  start_.assign(size_t(bw_) * bh_ + 1, 0);
  auto bucket_of = [&](const Vec2& p) {
    const Vec2 b = (p - grid_.origin_m) / bucket_m_;
    const int bx = std::clamp(int(std::floor(b.x())), 0, bw_ - 1);
    const int by = std::clamp(int(std::floor(b.y())), 0, bh_ - 1);
    return size_t(by) * bw_ + bx;
  };
  // counting sort of the targets by bucket
  std::vector<size_t> bucket(targets_.size());
  for (size_t i = 0; i < targets_.size(); ++i) ++start_[(bucket[i] = bucket_of(targets_[i].center_m)) + 1];
  for (size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
  order_.resize(targets_.size());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < targets_.size(); ++i) order_[fill[bucket[i]]++] = int(i);
}

void Ranger::Nearby(const Vec2& p, double radius_m, int self, std::vector<int>& out) const {
  out.clear();
  if (targets_.empty()) return;
  const double reach = radius_m + half_side_m_ * std::numbers::sqrt2;
  const Vec2 lo = (p - grid_.origin_m) / bucket_m_ - Vec2(reach, reach) / bucket_m_;
  const Vec2 hi = (p - grid_.origin_m) / bucket_m_ + Vec2(reach, reach) / bucket_m_;
  const int x0 = std::max(0, int(std::floor(lo.x()))), x1 = std::min(bw_ - 1, int(std::floor(hi.x())));
  const int y0 = std::max(0, int(std::floor(lo.y()))), y1 = std::min(bh_ - 1, int(std::floor(hi.y())));
  for (int by = y0; by <= y1; ++by)
    for (int bx = x0; bx <= x1; ++bx) {
      const size_t b = size_t(by) * bw_ + bx;
      for (int k = start_[b]; k < start_[b + 1]; ++k) {
        const int i = order_[k];
        if (i != self && (targets_[i].center_m - p).squaredNorm() <= reach * reach) out.push_back(i);
      }
    }
}

double Ranger::CastTargets(const Vec2& origin, const Vec2& dir, std::span<const int> candidates,
                           double max_m) const {
  const double bound = half_side_m_ * std::numbers::sqrt2;
  double best = INFINITY;
  for (int i : candidates) {
    const RangeTarget& t = targets_[i];
    // cheap reject with the square's bounding circle
    const Vec2 rel = t.center_m - origin;
    const double along = rel.dot(dir);
    const double across = rel.x() * dir.y() - rel.y() * dir.x();
    if (std::abs(across) > bound || along < -bound || along - bound > std::min(best, max_m)) continue;
    best = std::min(best, RayHitsSquare(origin, dir, t.center_m, t.cos_a, t.sin_a, half_side_m_));
  }
  return best;
}

}  // namespace arena
