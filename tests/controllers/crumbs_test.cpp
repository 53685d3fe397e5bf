#include "crumbs.h"

#include <gtest/gtest.h>

#include <numbers>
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

}  // namespace
}  // namespace arena::controllers
