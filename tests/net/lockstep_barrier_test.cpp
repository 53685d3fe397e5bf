#include "lockstep_barrier.h"

#include <gtest/gtest.h>

#include "net_test_world.h"

namespace arena::net {
namespace {

TEST(LockstepBarrier, OpensForTheAwaitedRobotsAndClosesOnTheLastAnswer) {
  boost::asio::io_context io;
  LockstepBarrier barrier(io);
  EXPECT_EQ(barrier.Open(4, [](int i) { return i != 2; }), 3);
  EXPECT_TRUE(barrier.awaiting(0));
  EXPECT_FALSE(barrier.awaiting(2));
  EXPECT_FALSE(barrier.awaiting(7)) << "out of range is not awaited";
  EXPECT_FALSE(barrier.Answer(0, 0.1, 0.0));
  EXPECT_FALSE(barrier.awaiting(0));
  EXPECT_TRUE(barrier.Drop(3));
  EXPECT_FALSE(barrier.Drop(3)) << "a robot is dropped once";
  EXPECT_EQ(barrier.awaiting_count(), 1);
  EXPECT_TRUE(barrier.Answer(1, 0.1, 0.0));
  EXPECT_EQ(barrier.awaiting_count(), 0);
}

TEST(LockstepBarrier, CloseAppliesTheDemandsAnsweredThisTick) {
  World world(testing::NetRoom(3), 5);
  boost::asio::io_context io;
  LockstepBarrier barrier(io);
  barrier.Open(3, [](int) { return true; });
  barrier.Answer(0, 0.4, 0.0);
  barrier.Answer(2, 0.0, 0.3);
  EXPECT_EQ(world.robot(0).demand_speed_mps, 0.0) << "nothing is applied before the barrier closes";
  barrier.Close(world);
  EXPECT_EQ(world.robot(0).demand_speed_mps, 0.4);
  EXPECT_EQ(world.robot(1).demand_speed_mps, 0.0) << "robot 1 sent nothing and keeps its demand";
  EXPECT_EQ(world.robot(2).demand_turn_radps, 0.3);
  // a demand is applied once: the next tick's answer replaces it, no answer keeps the world's
  world.SetDemand(0, 0.1, 0.0);
  barrier.Open(3, [](int) { return true; });
  barrier.Close(world);
  EXPECT_EQ(world.robot(0).demand_speed_mps, 0.1);
}

TEST(LockstepBarrier, TheDeadlineFiresOnceUnlessClosedOrRearmed) {
  boost::asio::io_context io;
  LockstepBarrier barrier(io);
  World world(testing::NetRoom(1), 5);
  int fired = 0, stale = 0;
  barrier.Open(1, [](int) { return true; });
  barrier.Arm(0.01, [&] { ++stale; });
  barrier.Arm(0.02, [&] { ++fired; });  // the next tick's deadline replaces the first
  io.run();
  EXPECT_EQ(stale, 0);
  EXPECT_EQ(fired, 1);
  io.restart();
  barrier.Arm(0.01, [&] { ++fired; });
  barrier.Close(world);
  io.run();
  EXPECT_EQ(fired, 1) << "closing the barrier cancels its deadline";
}

}  // namespace
}  // namespace arena::net
