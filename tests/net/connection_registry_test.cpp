#include "connection_registry.h"

#include <gtest/gtest.h>

#include "net_test_world.h"

namespace arena::net {
namespace {

using protocol::ErrorCode;

protocol::Join ById(std::vector<int> robots) {
  protocol::Join j;
  j.name = "by-id";
  j.robots = std::move(robots);
  return j;
}

protocol::Join ByCount(int count) {
  protocol::Join j;
  j.name = "by-count";
  j.count = count;
  return j;
}

TEST(ConnectionRegistry, AJoinClaimsTheRobotsItNames) {
  World world(testing::NetRoom(4), 1);
  ConnectionRegistry registry(4, 8);
  std::vector<int> ids;
  EXPECT_FALSE(registry.Claim(7, ById({3, 1}), world, ids));
  EXPECT_EQ(ids, (std::vector<int>{3, 1}));
  EXPECT_EQ(registry.owner(3), 7);
  EXPECT_EQ(registry.owner(1), 7);
  EXPECT_EQ(registry.owner(0), -1);
  EXPECT_EQ(registry.ClaimedCount(), 2);
  EXPECT_EQ(registry.record(3).controller, "by-id");
  EXPECT_TRUE(registry.record(1).claimed);
  EXPECT_EQ(registry.FreeRobots(world, 10), (std::vector<int>{0, 2}));
  EXPECT_EQ(registry.FreeRobots(world, 1), (std::vector<int>{0}));
}

TEST(ConnectionRegistry, AJoinByCountTakesTheFirstFreeRobots) {
  World world(testing::NetRoom(4), 1);
  ConnectionRegistry registry(4, 8);
  std::vector<int> ids;
  ASSERT_FALSE(registry.Claim(1, ById({1}), world, ids));
  world.SetBroken(2);
  ASSERT_FALSE(registry.Claim(2, ByCount(2), world, ids));
  EXPECT_EQ(ids, (std::vector<int>{0, 3})) << "robot 1 has an owner and robot 2 is broken";
}

TEST(ConnectionRegistry, ARefusedJoinClaimsNothing) {
  World world(testing::NetRoom(3), 1);
  ConnectionRegistry registry(3, 8);
  std::vector<int> ids;
  ASSERT_FALSE(registry.Claim(1, ById({0}), world, ids));
  auto e = registry.Claim(2, ById({2, 5}), world, ids);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->code, ErrorCode::kNoSuchRobot);
  EXPECT_EQ(e->robot, 5);
  e = registry.Claim(2, ById({2, 0}), world, ids);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->code, ErrorCode::kRobotTaken);
  EXPECT_EQ(e->robot, 0);
  e = registry.Claim(2, ByCount(3), world, ids);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->code, ErrorCode::kRobotTaken);
  EXPECT_EQ(e->message, "asked for 3 robots, 2 are free");
  EXPECT_TRUE(ids.empty());
  world.SetBroken(1);
  e = registry.Claim(2, ById({1}), world, ids);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->message, "robot 1 is broken");
  EXPECT_EQ(registry.owner(2), -1);
  EXPECT_EQ(registry.ClaimedCount(), 1);
}

TEST(ConnectionRegistry, ReleaseFreesOnlyTheRobotsTheSessionOwns) {
  World world(testing::NetRoom(3), 1);
  ConnectionRegistry registry(3, 8);
  std::vector<int> ids;
  ASSERT_FALSE(registry.Claim(1, ById({0, 1}), world, ids));
  EXPECT_TRUE(registry.Release(2, std::vector<int>{0, 1}).empty()) << "session 2 owns nothing";
  EXPECT_EQ(registry.Release(1, std::vector<int>{0, 1}), (std::vector<int>{0, 1}));
  EXPECT_EQ(registry.record(0).disconnects, 1);
  EXPECT_EQ(registry.ClaimedCount(), 0);
  EXPECT_TRUE(registry.ClaimedEver());
  // a free robot can be claimed again (realtime re-claim); the record keeps its history
  ASSERT_FALSE(registry.Claim(3, ById({0}), world, ids));
  EXPECT_EQ(registry.owner(0), 3);
  EXPECT_EQ(registry.record(0).disconnects, 1);
}

TEST(ConnectionRegistry, CheckOwnerNamesWhatIsWrong) {
  World world(testing::NetRoom(2), 1);
  ConnectionRegistry registry(2, 8);
  std::vector<int> ids;
  ASSERT_FALSE(registry.Claim(1, ById({0}), world, ids));
  EXPECT_FALSE(registry.CheckOwner(1, true, 0));
  EXPECT_EQ(registry.CheckOwner(1, false, 0)->code, ErrorCode::kNotJoined);
  EXPECT_EQ(registry.CheckOwner(1, true, 2)->code, ErrorCode::kNoSuchRobot);
  EXPECT_EQ(registry.CheckOwner(1, true, -1)->code, ErrorCode::kNoSuchRobot);
  EXPECT_EQ(registry.CheckOwner(2, true, 0)->code, ErrorCode::kNotOwner);
  EXPECT_EQ(registry.CheckOwner(1, true, 1)->robot, 1);
}

// sessions are real, on unconnected sockets: the registry only keeps and counts them
class NoHost : public SessionHost {
 public:
  void OnMessage(Session&, protocol::ClientMessage) override {}
  void OnClosed(Session&) override {}
  double RateClockSeconds() const override { return 0.0; }
};

TEST(ConnectionRegistry, KeepsAtMostMaxConnectionsAndCountsTheRefused) {
  boost::asio::io_context io;
  NoHost host;
  ConnectionRegistry registry(1, 2);
  const auto hour = std::chrono::hours(1);
  auto make = [&] {
    return std::make_shared<Session>(boost::asio::ip::tcp::socket(io), host, registry.NextId(), SessionLimits{});
  };
  EXPECT_TRUE(registry.Add(make(), 16, hour));
  EXPECT_TRUE(registry.Add(make(), 16, hour));
  EXPECT_FALSE(registry.Add(make(), 16, hour)) << "nobody has waited an hour to join: nobody makes room";
  EXPECT_EQ(registry.refused(), 1u);
  EXPECT_EQ(registry.sessions().size(), 2u);
  ASSERT_NE(registry.Find(1), nullptr);
  EXPECT_EQ(registry.Find(2), nullptr);
  registry.Remove(0);
  EXPECT_EQ(registry.Find(0), nullptr);
  EXPECT_TRUE(registry.Add(make(), 16, hour)) << "a closed connection frees its place";
}

TEST(ConnectionRegistry, TheOldestUnjoinedConnectionMakesRoom) {
  boost::asio::io_context io;
  NoHost host;
  ConnectionRegistry registry(1, 3);
  const auto now = std::chrono::seconds(0);
  auto make = [&] {
    return std::make_shared<Session>(boost::asio::ip::tcp::socket(io), host, registry.NextId(), SessionLimits{});
  };
  auto joined = make();
  joined->SetJoined("j", {0});
  ASSERT_TRUE(registry.Add(joined, 16, now));
  ASSERT_TRUE(registry.Add(make(), 16, now));  // id 1
  ASSERT_TRUE(registry.Add(make(), 16, now));  // id 2
  // full: the newcomer gets in, the oldest unjoined (1) is closed, the joined one stays
  EXPECT_TRUE(registry.Add(make(), 16, now));
  EXPECT_EQ(registry.evicted(), 1u);
  EXPECT_EQ(registry.Find(1), nullptr);
  EXPECT_NE(registry.Find(0), nullptr);
  EXPECT_NE(registry.Find(2), nullptr);
  EXPECT_NE(registry.Find(3), nullptr);
  EXPECT_EQ(registry.refused(), 0u);
  // at two unjoined per address, a third from the same address displaces that address's oldest
  ConnectionRegistry per_address(1, 10);
  ASSERT_TRUE(per_address.Add(make(), 2, now));
  ASSERT_TRUE(per_address.Add(make(), 2, now));
  const int first = per_address.sessions().begin()->first;
  EXPECT_TRUE(per_address.Add(make(), 2, now));
  EXPECT_EQ(per_address.sessions().size(), 2u);
  EXPECT_EQ(per_address.Find(first), nullptr);
  EXPECT_EQ(per_address.evicted(), 1u);
}

}  // namespace
}  // namespace arena::net
