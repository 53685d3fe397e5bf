#pragma once
// Realtime pacing: one tick every period of wall time, with no burst of catch-up ticks after
// falling behind; and the timings the metrics report for both modes.
// boost 1.74 asio needs std::exchange declared first
// clang-format off
#include <utility>
#include <boost/asio.hpp>
// clang-format on

#include <chrono>
#include <functional>
#include <vector>

namespace arena::net {

class TickClock {
 public:
  using Clock = std::chrono::steady_clock;

  explicit TickClock(boost::asio::io_context& io);

  /// Calls on_tick every period_s wall seconds from now until Stop(); records how late each call came.
  void StartRealtime(double period_s, std::function<void()> on_tick);

  /// Stops the realtime ticks; a tick in progress finishes.
  void Stop();

  /// Records how long one tick's stepping and publishing took.
  void RecordWork(Clock::duration work) { work_ms_.push_back(std::chrono::duration<double, std::milli>(work).count()); }

  /// Milliseconds each realtime tick started after it was due.
  const std::vector<double>& lateness_ms() const { return lateness_ms_; }
  /// Milliseconds each tick's work took.
  const std::vector<double>& work_ms() const { return work_ms_; }

 private:
  void Schedule();

  boost::asio::steady_timer timer_;
  Clock::duration period_{};
  Clock::time_point next_tick_at_;
  std::function<void()> on_tick_;
  bool running_ = false;
  std::vector<double> lateness_ms_, work_ms_;
};

/// Converts seconds to the steady clock's duration.
inline std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace arena::net
