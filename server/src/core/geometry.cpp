#include "arena/core/geometry.h"

#include <cmath>
#include <numbers>

namespace arena {

double RemainderTwoPi(double a) {
  constexpr double kPi = std::numbers::pi, kTwoPi = 2 * kPi;
  if (std::abs(a) < 0x1p40) {
    // n, the integer nearest a / 2 pi (by adding and taking away 1.5 * 2^52), may be one off only
    // where a / 2 pi is within a rounding of a half; otherwise a - n * 2 pi is the remainder,
    // which is representable, so the one rounding of a fused multiply-add leaves it exact. A
    // rounded difference within (-pi, pi) is the exact one's (rounding is monotone), so n was
    // the nearest integer; an exact zero takes a's sign, as IEEE's remainder gives it
    const double n = (a * (1 / kTwoPi) + 0x1.8p52) - 0x1.8p52;
    const double r = std::fma(-n, kTwoPi, a);
    if (r > -kPi && r < kPi) return r != 0 ? r : std::copysign(0.0, a);
  }
  return std::remainder(a, kTwoPi);
}

uint64_t MortonKey(uint32_t x, uint32_t y) {
  auto spread = [](uint64_t v) {
    v = (v | (v << 16)) & 0x0000ffff0000ffffull;
    v = (v | (v << 8)) & 0x00ff00ff00ff00ffull;
    v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0full;
    v = (v | (v << 2)) & 0x3333333333333333ull;
    v = (v | (v << 1)) & 0x5555555555555555ull;
    return v;
  };
  return spread(x) | (spread(y) << 1);
}

bool SquaresOverlap(const Vec2& ca, double angle_a, const Vec2& cb, double angle_b, double half_side) {
  const Vec2 d = cb - ca;
  const double dist2 = d.squaredNorm();
  if (dist2 > 8.0 * half_side * half_side) return false;  // beyond the sum of circumradii
  if (dist2 < 4.0 * half_side * half_side) return true;   // within the sum of inradii
  // separating axis test over the four face normals
  const Vec2 axes[4] = {Heading(angle_a), Heading(angle_a + M_PI / 2), Heading(angle_b), Heading(angle_b + M_PI / 2)};
  const Vec2 ua = axes[0], va = axes[1], ub = axes[2], vb = axes[3];
  for (const Vec2& n : axes) {
    const double ra = half_side * (std::abs(ua.dot(n)) + std::abs(va.dot(n)));
    const double rb = half_side * (std::abs(ub.dot(n)) + std::abs(vb.dot(n)));
    if (std::abs(d.dot(n)) > ra + rb) return false;
  }
  return true;
}

}  // namespace arena
