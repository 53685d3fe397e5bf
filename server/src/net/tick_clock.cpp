#include "tick_clock.h"

namespace arena::net {

TickClock::TickClock(boost::asio::io_context& io) : timer_(io) {}

void TickClock::StartRealtime(double period_s, std::function<void()> on_tick) {
  period_ = Seconds(period_s);
  on_tick_ = std::move(on_tick);
  running_ = true;
  next_tick_at_ = Clock::now() + period_;
  Schedule();
}

void TickClock::Stop() {
  running_ = false;
  timer_.cancel();
}

void TickClock::Schedule() {
  timer_.expires_at(next_tick_at_);
  timer_.async_wait([this](boost::system::error_code ec) {
    if (ec || !running_) return;
    const auto now = Clock::now();
    lateness_ms_.push_back(std::chrono::duration<double, std::milli>(now - next_tick_at_).count());
    on_tick_();
    if (!running_) return;
    next_tick_at_ += period_;
    if (next_tick_at_ < now) next_tick_at_ = now;  // fell behind: no burst of catch-up ticks
    Schedule();
  });
}

}  // namespace arena::net
