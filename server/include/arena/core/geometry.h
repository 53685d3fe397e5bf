#pragma once
// Small 2D helpers shared by the core: angles, rectangles and oriented squares.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace arena {

using Vec2 = Eigen::Vector2d;

/// std::remainder(a, 2 * pi), bit for bit, at a third of its cost where it can: a body's angle,
/// which Box2D never wraps, is more than a turn off once its robot has turned one and a half
/// times more one way than the other.
double RemainderTwoPi(double a);

/// Wraps an angle in radians into (-pi, pi].
inline double WrapAngle(double a) {
  constexpr double kPi = std::numbers::pi;
  if (a > -kPi && a <= kPi) return a;
  // one turn off, as a difference of two wrapped angles is: the subtraction is exact
  // (Sterbenz), so this is what std::remainder gives, cheaply
  const double b = a > 0 ? a - 2 * kPi : a + 2 * kPi;
  if (b > -kPi && b <= kPi) return b;
  a = RemainderTwoPi(a);
  return a <= -kPi ? a + 2 * kPi : a;
}

/// Morton (Z-order) code of a cell: cells near each other get codes near each other.
uint64_t MortonKey(uint32_t x, uint32_t y);

/// Unit vector for a heading in radians.
inline Vec2 Heading(double angle_rad) { return {std::cos(angle_rad), std::sin(angle_rad)}; }

/// Axis-aligned rectangle in metres, min inclusive, max exclusive.
struct Rect {
  Vec2 min_m = Vec2::Zero();
  Vec2 max_m = Vec2::Zero();
  bool Contains(const Vec2& p) const {
    return p.x() >= min_m.x() && p.x() < max_m.x() && p.y() >= min_m.y() && p.y() < max_m.y();
  }
  Vec2 Center() const { return 0.5 * (min_m + max_m); }
  Vec2 Size() const { return max_m - min_m; }
};

/// Distance along a ray (origin o, unit direction d) to a square of half-side h centred
/// at c rotated by angle a; returns +inf when the ray misses. Slab test in the box frame.
inline double RayHitsSquare(const Vec2& o, const Vec2& d, const Vec2& c, double cos_a, double sin_a, double h) {
  // ray in the square's frame
  const Vec2 r = o - c;
  const double ox = cos_a * r.x() + sin_a * r.y();
  const double oy = -sin_a * r.x() + cos_a * r.y();
  const double dx = cos_a * d.x() + sin_a * d.y();
  const double dy = -sin_a * d.x() + cos_a * d.y();
  double t0 = 0.0, t1 = INFINITY;
  auto slab = [&](double ov, double dv) {
    if (std::abs(dv) < 1e-12) return std::abs(ov) <= h;
    double ta = (-h - ov) / dv, tb = (h - ov) / dv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    return t0 <= t1;
  };
  if (!slab(ox, dx) || !slab(oy, dy)) return INFINITY;
  return t0;
}

/// True when two squares (centres, angles, half-sides) overlap: separating axis test.
bool SquaresOverlap(const Vec2& ca, double angle_a, const Vec2& cb, double angle_b, double half_side);

}  // namespace arena
