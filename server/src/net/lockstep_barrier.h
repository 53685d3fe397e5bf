#pragma once
// The lockstep barrier (PROTOCOL.md, lockstep): a tick advances once every awaited robot has
// answered with a demand, or when the deadline passes; demands are applied in robot order.
// boost 1.74 asio needs std::exchange declared first
// clang-format off
#include <utility>
#include <boost/asio.hpp>
// clang-format on

#include <functional>
#include <vector>

#include "arena/core/world.h"

namespace arena::net {

class LockstepBarrier {
 public:
  explicit LockstepBarrier(boost::asio::io_context& io);

  /// Awaits a demand from each of robot_count robots for which awaited(robot) holds; returns how many.
  int Open(int robot_count, const std::function<bool(int)>& awaited);

  /// Calls on_deadline once after deadline_s wall seconds unless Close() or another Arm() comes first.
  void Arm(double deadline_s, std::function<void()> on_deadline);

  /// Records robot's demand for this tick; returns true when it was the last one awaited.
  bool Answer(int robot, double speed_mps, double turn_rate_radps);

  /// Stops awaiting robot (it broke); returns true if it was awaited.
  bool Drop(int robot);

  /// Cancels the deadline and applies the recorded demands to world in robot order.
  void Close(World& world);

  /// Cancels the deadline.
  void Cancel();

  bool awaiting(int robot) const { return robot >= 0 && robot < int(awaiting_.size()) && awaiting_[robot]; }
  int awaiting_count() const { return awaiting_count_; }

 private:
  struct Pending {
    bool has = false;
    double speed_mps = 0.0, turn_rate_radps = 0.0;
  };
  boost::asio::steady_timer deadline_timer_;
  std::vector<char> awaiting_;
  std::vector<Pending> pending_;
  int awaiting_count_ = 0;
  unsigned generation_ = 0;  // a deadline armed for an earlier tick never fires late
};

}  // namespace arena::net
