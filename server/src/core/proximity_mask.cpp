#include "arena/core/proximity_mask.h"

#include <algorithm>

namespace arena {

void ProximityMask::Reset(const Rect& bounds) {
  origin_ = bounds.min_m;
  width_ = std::max(1, int(std::ceil((bounds.max_m.x() - bounds.min_m.x()) / kCell_m)));
  height_ = std::max(1, int(std::ceil((bounds.max_m.y() - bounds.min_m.y()) / kCell_m)));
  marked_.assign(size_t(width_) * height_, 0);
}

void ProximityMask::Mark(const Vec2& center, double radius_m) {
  // the square round the disc: every point outside its cells is farther than the radius
  const size_t x0 = Cell(center.x() - radius_m, origin_.x(), width_),
               x1 = Cell(center.x() + radius_m, origin_.x(), width_);
  const size_t y0 = Cell(center.y() - radius_m, origin_.y(), height_),
               y1 = Cell(center.y() + radius_m, origin_.y(), height_);
  for (size_t y = y0; y <= y1; ++y) std::fill(&marked_[y * width_ + x0], &marked_[y * width_ + x1] + 1, uint8_t(1));
}

}  // namespace arena
