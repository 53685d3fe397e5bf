#include "lockstep_barrier.h"

namespace arena::net {

LockstepBarrier::LockstepBarrier(boost::asio::io_context& io) : deadline_timer_(io) {}

int LockstepBarrier::Open(int robot_count, const std::function<bool(int)>& awaited) {
  awaiting_.assign(robot_count, 0);
  pending_.resize(robot_count);
  awaiting_count_ = 0;
  for (int i = 0; i < robot_count; ++i) {
    awaiting_[i] = awaited(i);
    awaiting_count_ += awaiting_[i];
  }
  return awaiting_count_;
}

void LockstepBarrier::Arm(double deadline_s, std::function<void()> on_deadline) {
  const unsigned generation = ++generation_;
  deadline_timer_.expires_after(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(deadline_s)));
  deadline_timer_.async_wait([this, generation, on_deadline = std::move(on_deadline)](boost::system::error_code ec) {
    if (!ec && generation == generation_) on_deadline();
  });
}

bool LockstepBarrier::Answer(int robot, double speed_mps, double turn_rate_radps) {
  pending_[robot] = {true, speed_mps, turn_rate_radps};
  awaiting_[robot] = 0;
  return --awaiting_count_ == 0;
}

bool LockstepBarrier::Drop(int robot) {
  if (!awaiting(robot)) return false;
  awaiting_[robot] = 0;
  --awaiting_count_;
  return true;
}

void LockstepBarrier::Close(World& world) {
  Cancel();
  // demands are applied in robot order: the same inputs give the same run
  for (int i = 0; i < int(pending_.size()); ++i)
    if (pending_[i].has) {
      world.SetDemand(i, pending_[i].speed_mps, pending_[i].turn_rate_radps);
      pending_[i].has = false;
    }
}

void LockstepBarrier::Cancel() {
  ++generation_;
  deadline_timer_.cancel();
}

}  // namespace arena::net
