#include "tick_clock.h"

#include <gtest/gtest.h>

#include <thread>

namespace arena::net {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

TEST(TickClock, TicksEveryPeriodUntilStopped) {
  boost::asio::io_context io;
  TickClock clock(io);
  std::vector<Clock::time_point> at;
  const auto start = Clock::now();
  clock.StartRealtime(0.01, [&] {
    at.push_back(Clock::now());
    if (at.size() == 5) clock.Stop();
  });
  io.run();
  ASSERT_EQ(at.size(), 5u);
  // a timer never fires early: tick k comes at least k periods after the start
  for (size_t k = 0; k < at.size(); ++k) EXPECT_GE(at[k] - start, milliseconds(10 * (k + 1))) << k;
  EXPECT_EQ(clock.lateness_ms().size(), 5u);
  for (double late : clock.lateness_ms()) EXPECT_GE(late, 0.0);
}

TEST(TickClock, FallingBehindGivesNoBurstOfCatchUpTicks) {
  boost::asio::io_context io;
  TickClock clock(io);
  std::vector<Clock::time_point> at;
  clock.StartRealtime(0.01, [&] {
    at.push_back(Clock::now());
    if (at.size() == 2) std::this_thread::sleep_for(milliseconds(80));  // eight periods of work
    if (at.size() == 5) clock.Stop();
  });
  io.run();
  ASSERT_EQ(at.size(), 5u);
  // after the slow tick the clock restarts from now: the late ticks come at once, then one per
  // period; catching up would fire the seven missed ticks back to back
  EXPECT_GE(at[2] - at[1], milliseconds(80));
  EXPECT_GE(at[4] - at[2], milliseconds(5));
}

TEST(TickClock, RecordsTheWorkOfEachTick) {
  boost::asio::io_context io;
  TickClock clock(io);
  clock.RecordWork(milliseconds(3));
  clock.RecordWork(std::chrono::microseconds(1500));
  ASSERT_EQ(clock.work_ms().size(), 2u);
  EXPECT_DOUBLE_EQ(clock.work_ms()[0], 3.0);
  EXPECT_DOUBLE_EQ(clock.work_ms()[1], 1.5);
}

}  // namespace
}  // namespace arena::net
