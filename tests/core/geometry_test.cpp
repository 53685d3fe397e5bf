#include "arena/core/geometry.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "arena/core/rng.h"

namespace arena {
namespace {

constexpr double kPi = std::numbers::pi;

// what WrapAngle gave when it called std::remainder for every angle more than a turn off
double WrapByRemainder(double a) {
  if (a > -kPi && a <= kPi) return a;
  const double b = a > 0 ? a - 2 * kPi : a + 2 * kPi;
  if (b > -kPi && b <= kPi) return b;
  a = std::remainder(a, 2 * kPi);
  return a <= -kPi ? a + 2 * kPi : a;
}

// the angles a body reaches, and those a rounding away from where the nearest turn is a tie
std::vector<double> Angles() {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> angles{0.0,      -0.0,   kPi,     -kPi,  2 * kPi, -2 * kPi, 3 * kPi,
                             -3 * kPi, 0x1p40, -0x1p40, 1e300, inf,     nan};
  Rng rng(11);
  for (int i = 0; i < 400000; ++i) {
    const double magnitude = std::pow(10.0, -3 + 18 * rng.Uniform());  // 1e-3 to 1e15 rad
    angles.push_back(rng.Uniform() < 0.5 ? magnitude : -magnitude);
  }
  for (double k = 1; k < 2e6; k = k < 1000 ? k + 2 : std::round(k * 1.01) + 1) {  // odd multiples of pi
    for (const double sign : {1.0, -1.0}) {
      double a = sign * k * kPi, up = a, down = a;
      angles.push_back(a);
      for (int ulp = 0; ulp < 4; ++ulp) {
        up = std::nextafter(up, INFINITY);
        down = std::nextafter(down, -INFINITY);
        angles.push_back(up);
        angles.push_back(down);
      }
    }
  }
  return angles;
}

TEST(Geometry, RemainderTwoPiIsStdRemainderBitForBit) {
  int fast = 0;
  for (const double a : Angles()) {
    const double want = std::remainder(a, 2 * kPi), got = RemainderTwoPi(a);
    if (std::isnan(want)) {
      EXPECT_TRUE(std::isnan(got)) << a;
      continue;
    }
    ASSERT_EQ(std::bit_cast<uint64_t>(got), std::bit_cast<uint64_t>(want)) << std::hexfloat << a;
    fast += std::abs(a) < 0x1p40;
  }
  EXPECT_GT(fast, 300000);  // most of them where the fused multiply-add answers
}

TEST(Geometry, WrapAngleIsTheRemainderIntoMinusPiToPi) {
  for (const double a : Angles()) {
    const double w = WrapAngle(a);
    if (!std::isfinite(a)) continue;
    ASSERT_EQ(std::bit_cast<uint64_t>(w), std::bit_cast<uint64_t>(WrapByRemainder(a))) << std::hexfloat << a;
    ASSERT_GT(w, -kPi) << a;
    ASSERT_LE(w, kPi) << a;
  }
}

}  // namespace
}  // namespace arena
