#pragma once
// Where the robots that Box2D solves may be seen from: a coarse grid whose marked cells hold every
// point within a radius of a marked centre. A robot in an unmarked cell sees none of them, so its
// sensing does not wait for their step (World::Step).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "arena/core/geometry.h"

namespace arena {

class ProximityMask {
 public:
  /// Unmarks everything and covers `bounds` (points outside it fall in its edge cells).
  void Reset(const Rect& bounds);

  /// Marks every cell that holds a point within `radius_m` of `center`.
  void Mark(const Vec2& center, double radius_m);

  /// Whether `p` is farther than the radius from every centre marked since Reset.
  bool Clear(const Vec2& p) const {
    return !marked_[Cell(p.y(), origin_.y(), height_) * width_ + Cell(p.x(), origin_.x(), width_)];
  }

 private:
  // 1 m: a solved robot's sonar neighbourhood (5.4 m) marks about 1.5 times its area
  static constexpr double kCell_m = 1.0;
  // the clamp is monotone, so a point between two others falls in a cell between theirs
  static size_t Cell(double v, double origin, int count) {
    return size_t(std::clamp(std::floor((v - origin) / kCell_m), 0.0, double(count - 1)));
  }
  Vec2 origin_ = Vec2::Zero();
  int width_ = 1, height_ = 1;
  std::vector<uint8_t> marked_ = {0};
};

}  // namespace arena
