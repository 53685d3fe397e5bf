#include "crumbs.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace arena::controllers {
namespace {

TEST(CircularMean, AcrossPlusMinusPi) {
  const std::vector<double> across = {3.1, -3.1};
  EXPECT_NEAR(std::abs(*CircularMean(across)), std::numbers::pi, 1e-9) << "not 0, as an arithmetic mean would say";
  const std::vector<double> quarter = {0.0, std::numbers::pi / 2};
  EXPECT_NEAR(*CircularMean(quarter), std::numbers::pi / 4, 1e-12);
  const std::vector<double> opposite = {0.0, std::numbers::pi};
  EXPECT_FALSE(CircularMean(opposite)) << "opposite headings cancel";
  EXPECT_FALSE(CircularMean(std::vector<double>{}));
}

TEST(GlobalCrumbs, NearbyMeanAndExpiryAfterTwentySeconds) {
  GlobalCrumbs g(20.0);
  const std::vector<protocol::Crumb> trail = {{1.0, 1.0, 3.0, 0.0}, {1.5, 1.0, -3.0, 0.5}, {10.0, 10.0, 0.0, 1.0}};
  g.Add(trail, 5.0);
  EXPECT_EQ(g.size(), 3u);
  auto near = g.MeanHeadingNear(1.2, 1.1, 1.0);
  ASSERT_TRUE(near);
  EXPECT_NEAR(std::abs(*near), std::numbers::pi, 0.01);
  EXPECT_FALSE(g.MeanHeadingNear(5.0, 5.0, 1.0)) << "no crumb within the radius";
  // 20 s after they arrived, not after they were dropped
  g.Expire(24.9);
  EXPECT_TRUE(g.MeanHeadingNear(1.2, 1.1, 1.0));
  g.Add(std::vector<protocol::Crumb>{{5.0, 5.0, 1.0, 20.0}}, 20.0);
  g.Expire(25.0);
  EXPECT_FALSE(g.MeanHeadingNear(1.2, 1.1, 1.0)) << "the first three evaporated";
  EXPECT_NEAR(*g.MeanHeadingNear(5.0, 5.0, 0.1), 1.0, 1e-12) << "the later one lives on";
  g.Expire(40.0);
  EXPECT_FALSE(g.MeanHeadingNear(5.0, 5.0, 0.1));
}

TEST(GlobalCrumbs, LifetimeFromTheDrop) {
  GlobalCrumbs g(20.0, /*from_drop=*/true);
  // an old path (dropped at 0 s) arrives after a newer one (dropped at 10 s)
  g.Add(std::vector<protocol::Crumb>{{5.0, 5.0, 1.0, 10.0}}, 12.0);
  g.Add(std::vector<protocol::Crumb>{{1.0, 1.0, 2.0, 0.0}}, 15.0);
  g.Expire(19.9);
  EXPECT_EQ(g.Live().size(), 2u);
  g.Expire(20.0);
  EXPECT_FALSE(g.MeanHeadingNear(1.0, 1.0, 0.1)) << "20 s after it was dropped, though it arrived later";
  EXPECT_TRUE(g.MeanHeadingNear(5.0, 5.0, 0.1));
  ASSERT_EQ(g.Live().size(), 1u);
  EXPECT_DOUBLE_EQ(g.Live()[0].time_s, 10.0);
}

// What MeanHeadingNear means: every live crumb, in order of arrival, tested by distance
// (tests/python/test_controllers.py checks the Python twin's grid against the same).
std::optional<double> ScanOfTheWholeList(const std::vector<protocol::Crumb>& live, double x_m, double y_m,
                                         double radius_m) {
  double sx = 0, sy = 0;
  int n = 0;
  for (const auto& c : live) {
    const double dx = c.x_m - x_m, dy = c.y_m - y_m;
    if (dx * dx + dy * dy > radius_m * radius_m) continue;
    sx += std::cos(c.heading_rad);
    sy += std::sin(c.heading_rad);
    ++n;
  }
  if (n == 0 || std::hypot(sx, sy) < 1e-9 * n) return std::nullopt;
  return std::atan2(sy, sx);
}

TEST(GlobalCrumbs, TheMeanIsThatOfEveryLiveCrumbWithinTheRadiusInOrderOfArrival) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (bool from_drop : {false, true}) {
    GlobalCrumbs g(30.0, from_drop);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> pos(-12.0, 12.0), heading(-3.2, 3.2), late(0.0, 25.0);
    // coordinates at and near the Python twin's cell edges, and coordinates with no cell
    std::vector<double> odd = {0.0,   -0.0, 2.0,  -2.0, 1.9999999999999998, 4.0000000000000009, 1e9,
                               -1e12, inf,  -inf, nan};
    for (int t = 0; t < 400; ++t) {
      std::vector<protocol::Crumb> arrived;
      for (int k = 0; k < 12; ++k) {
        const double x = k == 0 ? odd[size_t(t) % odd.size()] : pos(rng);
        arrived.push_back({x, pos(rng), heading(rng), from_drop ? t * 0.5 - late(rng) : t * 0.5});
      }
      g.Add(arrived, t * 0.5);
      g.Expire(t * 0.5);
      const auto live = g.Live();
      for (double radius : {0.0, 0.7, 2.0, 3.99, -2.0, 30.0, nan}) {
        for (int q = 0; q < 4; ++q) {
          const double x = q == 0 ? odd[size_t(t + 3) % odd.size()] : pos(rng), y = pos(rng);
          const auto got = g.MeanHeadingNear(x, y, radius), want = ScanOfTheWholeList(live, x, y, radius);
          ASSERT_EQ(got.has_value(), want.has_value()) << t << " " << x << " " << y << " " << radius;
          if (got) {
            ASSERT_EQ(std::bit_cast<uint64_t>(*got), std::bit_cast<uint64_t>(*want)) << t << " " << radius;
          }
        }
      }
    }
    EXPECT_LT(g.size(), 400u * 12) << "the list was compacted on the way";
  }
}

TEST(GlobalCrumbs, AHeadingThatIsNotFiniteMakesTheMeanNaN) {
  GlobalCrumbs g(20.0);
  g.Add(std::vector<protocol::Crumb>{{0.0, 0.0, std::numeric_limits<double>::infinity(), 0.0}, {9.0, 9.0, 0.5, 0.0}},
        0.0);
  EXPECT_TRUE(std::isnan(g.MeanHeadingNear(0.0, 0.0, 1.0).value_or(0.0))) << "as in the Python twin";
  EXPECT_DOUBLE_EQ(g.MeanHeadingNear(9.0, 9.0, 1.0).value_or(0.0), 0.5);
}

}  // namespace
}  // namespace arena::controllers
